// The linkage drawing's arithmetic, without the DOM: which crank angle belongs to a % of the gait
// cycle, and the pose at any crank angle interpolated from a /simulate sweep. Pure functions, so
// they can be checked against saved API answers outside a browser.
//
// Conventions (MECHANISM.md, openapi Sample/SideFit):
// - a leg's crank angle phi1 is measured from +x, counter-clockwise positive;
// - a fit leg's phase_deg is that leg's phi1 at its heel strike (0 % of its cycle);
// - one crank turn is one gait cycle, turning clockwise (phi1 decreasing) when the crank speed is
//   negative, so phi1(p) = phase_deg - 360 p / 100 for a negative speed;
// - the right leg's crank is the left leg's plus 180 degrees, and a /simulate sample's crank_deg
//   is the MOTOR angle (the left leg's phi1) even for side = "right".

/** Degrees folded into [0, 360). */
export function mod360(deg) {
  const r = deg % 360;
  return r < 0 ? r + 360 : r;
}

/**
 * The crank angles at `percent` of the leg's gait cycle.
 * @param {number} percent 0..100 (100 is the next heel strike, the same pose as 0)
 * @param {{phaseDeg:number, crankSpeedRadS:number, side:"left"|"right"}} leg
 * @returns {{legDeg:number, motorDeg:number}} the leg's own phi1, and the motor angle (the left
 *   leg's phi1, what /simulate's crank_deg is), both in [0, 360)
 */
export function crankAtPercent(percent, { phaseDeg, crankSpeedRadS, side }) {
  const direction = crankSpeedRadS < 0 ? -1 : 1;
  const legDeg = mod360(phaseDeg + direction * 3.6 * percent);
  const motorDeg = mod360(legDeg - (side === "right" ? 180 : 0));
  return { legDeg, motorDeg };
}

/** The inverse of crankAtPercent for the leg's own phi1: % of the cycle in [0, 100). */
export function percentAtCrank(legDeg, { phaseDeg, crankSpeedRadS }) {
  const direction = crankSpeedRadS < 0 ? -1 : 1;
  return mod360(direction * (legDeg - phaseDeg)) / 3.6;
}

/** Seconds per gait cycle at this crank speed (one crank turn per cycle). */
export function cycleSeconds(crankSpeedRadS) {
  return (2 * Math.PI) / Math.abs(crankSpeedRadS);
}

const JOINTS = ["B", "C", "D", "G", "H", "I", "M"];

/**
 * The pose at motor angle `motorDeg`, linearly interpolated between the two neighbouring samples
 * of a sweep whose sample k is at 360 k / N degrees (the /simulate contract).
 * @returns {{hip:number, knee:number, joints:Object<string,[number,number]>}}
 */
export function poseAt(samples, motorDeg) {
  const n = samples.length;
  const x = (mod360(motorDeg) / 360) * n;
  const k = Math.floor(x) % n;
  const t = x - Math.floor(x);
  const a = samples[k];
  const b = samples[(k + 1) % n];
  const lerp = (u, v) => u + (v - u) * t;
  const joints = {};
  for (const name of JOINTS) {
    const [ax, ay] = a.joints[name];
    const [bx, by] = b.joints[name];
    joints[name] = [lerp(ax, bx), lerp(ay, by)];
  }
  return {
    hip: lerp(a.hip_flexion_deg, b.hip_flexion_deg),
    knee: lerp(a.knee_flexion_deg, b.knee_flexion_deg),
    joints,
  };
}
