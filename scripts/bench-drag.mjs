// Dragging the length slider (npm run bench; docs/performance.md "Browser: dragging the length slider"): real mouse
// input on the slider at ~60 moves a second, in the single view and in the 6-panel compare view.
// - latency: each `input` event (its own timeStamp) → the first animation frame at which every panel shows that
//   length or a later one of the same drag (the app may skip values; the newest wins). p50 / p95 over all events.
// - dropped frames: animation-frame intervals over 33.4 ms (two 60 Hz frames) while dragging, and the longest;
// - main-thread stalls: gaps over 33 ms in a 4 ms setTimeout heartbeat (what decoding on the main thread costs the
//   page: a stalled main thread neither draws nor takes input).
// One page per contender, kept open; drags interleave contenders (up, then down, …) so all meet the same load.

const quantile = (xs, q) => (xs.length ? [...xs].sort((a, b) => a - b)[Math.min(xs.length - 1, Math.floor(q * xs.length))] : NaN);

const LOW = 40;
const HIGH = 100;

/** Starts recording inputs, frames and main-thread gaps in the page. */
const instrument = (page) =>
  page.evaluate(() => {
    const rec = { inputs: [], frames: [], gaps: [], on: true };
    window.__drag = rec;
    const slider = document.getElementById('length');
    slider.addEventListener('input', (e) => rec.on && rec.inputs.push({ v: Number(slider.value), t: e.timeStamp }), { capture: true });
    const shown = () => {
      const p = window.inrMotion.panels;
      return p.length && p.every((x) => x.frames === p[0].frames) ? p[0].frames : -1;
    };
    const frame = () => {
      if (!rec.on) return;
      rec.frames.push({ t: performance.now(), shown: shown() });
      requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
    let last = performance.now();
    const beat = () => {
      if (!rec.on) return;
      const now = performance.now();
      rec.gaps.push(now - last);
      last = now;
      setTimeout(beat, 4);
    };
    setTimeout(beat, 4);
  });

async function setPlaying(page, on) {
  if ((await page.evaluate(() => window.inrMotion.playing)) !== on) {
    await page.evaluate(() => document.activeElement?.blur()); // Space on the focused slider is not the app's
    await page.keyboard.press('Space');
  }
  await page.waitForFunction((v) => window.inrMotion.playing === v, on);
}

/** One drag from `from` to `to` (lengths) with real mouse moves; returns the page's records. */
async function drag(page, from, to) {
  const box = await page.locator('#length').boundingBox();
  const [min, max] = await page.evaluate(() => {
    const s = document.getElementById('length');
    return [Number(s.min), Number(s.max)];
  });
  // Chromium's range thumb is 16 px wide: value v sits at left + 8 + (v − min) / (max − min) · (width − 16)
  const x = (v) => box.x + 8 + ((v - min) / (max - min)) * (box.width - 16);
  const y = box.y + box.height / 2;
  await page.mouse.move(x(from), y);
  await page.mouse.down();
  await instrument(page);
  const step = from < to ? 1 : -1;
  for (let v = from + step; v !== to + step; v += step) {
    await page.mouse.move(x(v), y);
    await page.waitForTimeout(16);
  }
  await page.mouse.up();
  const final = await page.evaluate(() => Number(document.getElementById('length').value));
  await page.waitForFunction((f) => window.__drag.frames.at(-1)?.shown === f, final, { timeout: 20_000 }).catch(() => undefined);
  await page.waitForTimeout(100);
  return page.evaluate(() => {
    window.__drag.on = false;
    return window.__drag;
  });
}

/** Latency per input, dropped frames and stalls of one drag's records (`up`: the drag's direction). */
function analyse(rec, up) {
  const latencies = [];
  for (const inp of rec.inputs) {
    const f = rec.frames.find((fr) => fr.t >= inp.t && fr.shown > 0 && (up ? fr.shown >= inp.v : fr.shown <= inp.v));
    if (f) latencies.push(f.t - inp.t);
  }
  const t0 = rec.inputs[0]?.t ?? 0;
  const t1 = rec.inputs.at(-1)?.t ?? 0;
  const during = rec.frames.filter((f) => f.t >= t0 && f.t <= t1 + 200);
  const intervals = during.slice(1).map((f, i) => f.t - during[i].t);
  return { latencies, missing: rec.inputs.length - latencies.length, intervals, gaps: rec.gaps, inputs: rec.inputs.length };
}

/**
 * `contenders`: [name, page] with each page loaded at length LOW and ready. Returns per contender: latency p50 /
 * p95 / max (ms), inputs, frames over 33.4 ms and the longest frame, main-thread stalls over 33 ms and the longest.
 */
export async function dragBench(contenders, { drags = 2, log = () => undefined } = {}) {
  const acc = Object.fromEntries(contenders.map(([n]) => [n, { latencies: [], missing: 0, intervals: [], gaps: [], inputs: 0 }]));
  for (let d = 0; d < drags; d++) {
    const up = d % 2 === 0;
    for (const [name, page] of contenders) {
      // Only the page being dragged plays (Space toggles its clock); the others draw nothing meanwhile.
      for (const [, other] of contenders) await setPlaying(other, other === page);
      await page.bringToFront();
      const t0 = Date.now();
      const r = analyse(await drag(page, up ? LOW : HIGH, up ? HIGH : LOW), up);
      log(`drag ${d + 1}/${drags} ${name}: ${r.inputs} inputs, ${((Date.now() - t0) / 1000).toFixed(1)} s`);
      const a = acc[name];
      a.latencies.push(...r.latencies);
      a.intervals.push(...r.intervals);
      a.gaps.push(...r.gaps);
      a.missing += r.missing;
      a.inputs += r.inputs;
    }
  }
  const out = {};
  for (const [name, a] of Object.entries(acc)) {
    out[name] = {
      latency_p50_ms: quantile(a.latencies, 0.5), latency_p95_ms: quantile(a.latencies, 0.95), latency_max_ms: Math.max(...a.latencies),
      inputs: a.inputs, inputs_never_shown: a.missing, frames: a.intervals.length + drags,
      frames_over_33ms: a.intervals.filter((x) => x > 33.4).length, longest_frame_ms: Math.max(...a.intervals),
      frame_p50_ms: quantile(a.intervals, 0.5),
      stalls_over_33ms: a.gaps.filter((x) => x > 33).length, longest_stall_ms: Math.max(...a.gaps),
    };
    const o = out[name];
    log(`drag ${name}: input → on screen p50 ${o.latency_p50_ms.toFixed(0)} ms, p95 ${o.latency_p95_ms.toFixed(0)} ms (${o.inputs} inputs); frames > 33 ms ${o.frames_over_33ms}/${o.frames} (longest ${o.longest_frame_ms.toFixed(0)} ms); main-thread stalls > 33 ms ${o.stalls_over_33ms} (longest ${o.longest_stall_ms.toFixed(0)} ms)`);
  }
  return out;
}

export const DRAG_QUERIES = { single: `view=single&action=walk&length=${LOW}`, compare6: `view=compare&preset=seeds&panels=6&action=walk&length=${LOW}` };

/** The "## Browser: dragging the length slider" section. */
export function dragSection(r, { date, command, baselineRev }) {
  const f = (v) => (Number.isFinite(v) ? v.toFixed(0) : '—');
  return [
    '## Browser: dragging the length slider',
    '',
    `Measured by \`${command}\` on ${date.slice(0, 16).replace('T', ' ')} UTC (headless Chromium, SwiftShader WebGL, the shared`,
    `2-core machine; scripts/bench-drag.mjs): real mouse drags of the walk's length slider ${LOW} ↔ ${HIGH} frames at ~60 moves a second,`,
    'one page per contender, drags interleaved. Latency: an `input` event (its timeStamp) → the first animation frame at which',
    'every panel shows that length or a later one of the same drag. Frames over 33 ms: animation-frame intervals while',
    'dragging (SwiftShader rasterises on the CPU, so the 6-panel view is slow to draw with or without decoding). Stalls: gaps',
    'over 33 ms in a 4 ms main-thread heartbeat — main-thread work such as decoding. Targets: p95 ≤ 50 ms with 6 panels, no',
    'frame longer than 33 ms from decoding.',
    baselineRev ? `"before" rows are the build of ${baselineRev} in the same run.` : '',
    '',
    '| Contender | input → on screen p50 | p95 | max | inputs | frames > 33 ms | longest frame | main-thread stalls > 33 ms | longest stall |',
    '| --- | --- | --- | --- | --- | --- | --- | --- | --- |',
    ...Object.entries(r).map(([n, o]) => `| ${n} | ${f(o.latency_p50_ms)} ms | ${f(o.latency_p95_ms)} ms | ${f(o.latency_max_ms)} ms | ${o.inputs} | ${o.frames_over_33ms} / ${o.frames} | ${f(o.longest_frame_ms)} ms | ${o.stalls_over_33ms} | ${f(o.longest_stall_ms)} ms |`),
    '',
  ].filter((l, i, a) => l !== '' || a[i - 1] !== '').join('\n');
}
