/** One place for the scene's colours: left and right sides must be told apart at a glance. */
import type { Side } from '../kinematics/skeleton';

export const palette = {
  background: 0xf1f4f8,
  ground: 0xe6eaf0,
  gridMajor: 0xc2cad5,
  gridMinor: 0xdbe0e7,
  shadow: 0x1c2130,
  trail: 0x7c8aa0,
  side: { left: 0x2f7cf6, right: 0xf0662e, centre: 0x4a5566 } satisfies Record<Side, number>,
  real: 0x3aa674,
  /** The mannequin: a warm neutral torso and head, limbs tinted by side (lighter than the sticks). */
  body: { left: 0x6f9ff0, right: 0xf08d5f, centre: 0xd8c3a5 } satisfies Record<Side, number>,
};
