/**
 * The latent map (view=map): an SVG of one action's map — GMM components as 2σ ellipses (opacity ∝ weight at
 * the chosen length), training sequences as points (hover: length and source; click: play its reconstruction),
 * click anywhere else to generate from that point; the current motion's code is marked. It draws plain numbers
 * (generator/code-steer.ts's MapPicture) and reports clicks; it knows nothing of GMMs or axes.
 */
import type { MapPicture } from '../generator/code-steer';
import { roundPoint } from './explore-state';

const NS = 'http://www.w3.org/2000/svg';

export interface MapMarks {
  /** The current motion's code on the map. */
  code: [number, number] | null;
  /** The clicked point (for a point steer), or null. */
  requested: [number, number] | null;
  /** The training sequence being played, or null. */
  sequence: number | null;
}

function svg<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string | number>, parent?: Element): SVGElementTagNameMap[K] {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  parent?.append(e);
  return e;
}

export class LatentMapView {
  private readonly svg: SVGSVGElement;
  private readonly layers: { comps: SVGGElement; points: SVGGElement; marks: SVGGElement };
  private readonly tip: HTMLElement;
  private readonly caption: HTMLElement;
  private readonly notice: HTMLElement;
  private picture: MapPicture | null = null;
  private unit = 1;

  constructor(
    private readonly root: HTMLElement,
    onPoint: (point: [number, number]) => void,
    onSequence: (index: number) => void,
  ) {
    root.replaceChildren();
    const head = document.createElement('div');
    head.className = 'map-head';
    this.caption = document.createElement('span');
    head.append(this.caption);
    this.svg = svg('svg', { class: 'map-svg', role: 'img', 'aria-label': 'Latent map: click to generate from a point' });
    this.layers = { comps: svg('g', { class: 'map-components' }, this.svg), points: svg('g', { class: 'map-points' }, this.svg), marks: svg('g', { class: 'map-marks' }, this.svg) };
    this.tip = document.createElement('div');
    this.tip.className = 'map-tip';
    this.tip.hidden = true;
    this.notice = document.createElement('p');
    this.notice.className = 'map-notice';
    this.notice.hidden = true;
    const legend = document.createElement('p');
    legend.className = 'map-legend';
    legend.textContent = 'Dots: training sequences (click to play one). Ellipses: GMM components at this length. Click elsewhere to generate from that point. ✕: the motion playing.';
    root.append(head, this.svg, this.tip, legend, this.notice);
    // Keep OrbitControls (under the map) from taking the pointer.
    root.addEventListener('pointerdown', (e) => e.stopPropagation());
    root.addEventListener('wheel', (e) => e.stopPropagation());
    this.svg.addEventListener('click', (e) => {
      const target = e.target as Element;
      const index = target.getAttribute('data-index');
      if (index !== null) return onSequence(Number(index));
      const p = this.toMap(e.clientX, e.clientY);
      if (p) onPoint([roundPoint(p[0]), roundPoint(p[1])]);
    });
    this.svg.addEventListener('pointermove', (e) => {
      const index = (e.target as Element).getAttribute('data-index');
      const pt = index !== null ? this.picture?.points[Number(index)] : undefined;
      if (!pt) return void (this.tip.hidden = true);
      this.tip.textContent = `${pt.length} frames · ${pt.source}`;
      const r = root.getBoundingClientRect();
      this.tip.style.left = `${e.clientX - r.left + 12}px`;
      this.tip.style.top = `${e.clientY - r.top + 12}px`;
      this.tip.hidden = false;
    });
    this.svg.addEventListener('pointerleave', () => (this.tip.hidden = true));
  }

  /** Map coordinates of a client pixel (y up), or null before a picture is shown. */
  toMap(clientX: number, clientY: number): [number, number] | null {
    const m = this.svg.getScreenCTM();
    if (!m || !this.picture) return null;
    const p = new DOMPoint(clientX, clientY).matrixTransform(m.inverse());
    return [p.x, -p.y];
  }

  /** Client pixel of a map point (the inverse of toMap). */
  toClient(point: [number, number]): [number, number] | null {
    const m = this.svg.getScreenCTM();
    if (!m) return null;
    const p = new DOMPoint(point[0], -point[1]).matrixTransform(m);
    return [p.x, p.y];
  }

  showUnavailable(message: string): void {
    this.picture = null;
    this.root.dataset['state'] = 'unavailable';
    this.caption.textContent = 'Latent map';
    this.notice.textContent = message;
    this.notice.hidden = false;
    this.svg.style.display = 'none';
    for (const g of Object.values(this.layers)) g.replaceChildren();
  }

  show(picture: MapPicture, label: string): void {
    this.picture = picture;
    this.root.dataset['state'] = 'ready';
    this.notice.hidden = true;
    this.svg.style.display = '';
    const pct = (v: number) => `${(100 * v).toFixed(0)} %`;
    this.caption.textContent = `${label}: ${picture.points.length} training sequences · PC1 ${pct(picture.explained[0])}, PC2 ${pct(picture.explained[1])} of the variance`;
    const xs = picture.points.map((p) => p.x).concat(picture.components.map((c) => c.centre[0]));
    const ys = picture.points.map((p) => p.y).concat(picture.components.map((c) => c.centre[1]));
    const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
    const span = Math.max(x1 - x0, y1 - y0, 1e-6);
    const pad = span * 0.12;
    this.unit = span / 100;
    this.svg.setAttribute('viewBox', `${x0 - pad} ${-y1 - pad} ${x1 - x0 + 2 * pad} ${y1 - y0 + 2 * pad}`);
    const { comps, points } = this.layers;
    comps.replaceChildren();
    const top = Math.max(...picture.components.map((c) => c.weight), 1e-12);
    for (const c of picture.components) {
      // 2σ ellipse of the projected covariance [xx, xy, yy]: eigenvalues and the major axis' angle.
      const [a, b, d] = c.cov;
      const mid = (a + d) / 2, rad = Math.hypot((a - d) / 2, b);
      const l1 = Math.max(mid + rad, 0), l2 = Math.max(mid - rad, 0);
      const angle = (Math.atan2(2 * b, a - d) / 2) * (180 / Math.PI);
      svg('ellipse', { cx: c.centre[0], cy: -c.centre[1], rx: 2 * Math.sqrt(l1), ry: 2 * Math.sqrt(l2), transform: `rotate(${-angle} ${c.centre[0]} ${-c.centre[1]})`, 'fill-opacity': (0.06 + 0.3 * (c.weight / top)).toFixed(3), class: 'map-component' }, comps);
    }
    points.replaceChildren();
    picture.points.forEach((p, i) => {
      const dot = svg('circle', { cx: p.x, cy: -p.y, r: 1.4 * this.unit, class: 'map-point', 'data-index': i }, points);
      svg('title', {}, dot).textContent = `${p.length} frames · ${p.source}`;
    });
  }

  mark(marks: MapMarks): void {
    const g = this.layers.marks;
    g.replaceChildren();
    if (!this.picture) return;
    for (const el of this.layers.points.children) el.classList.toggle('selected', marks.sequence !== null && el.getAttribute('data-index') === String(marks.sequence));
    const u = this.unit;
    if (marks.requested) svg('circle', { cx: marks.requested[0], cy: -marks.requested[1], r: 3.2 * u, class: 'map-requested' }, g);
    if (marks.code) {
      const [x, y] = [marks.code[0], -marks.code[1]];
      svg('path', { d: `M${x - 2.4 * u},${y - 2.4 * u}L${x + 2.4 * u},${y + 2.4 * u}M${x - 2.4 * u},${y + 2.4 * u}L${x + 2.4 * u},${y - 2.4 * u}`, class: 'map-code' }, g);
    }
  }
}
