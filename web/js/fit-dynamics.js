// The fit's dynamics on the page (DYNAMICS.md): the drive torque and power the one motor must
// deliver over the gait cycle, for each leg and for the motor driving both, the largest load at
// every joint, and the profile's motor limits against them. Every figure is for an unloaded
// leg (no ground contact): the section says so first, in plain words.

import { h, fmt } from "./dom.js";
import { cyclePlot } from "./plots.js";

const JOINT_ORDER = ["A", "B", "C", "E", "D_DG", "D_DI", "G", "F", "H", "I"];
// DYNAMICS.md's table: which parts each force is between (the first part's force on the second).
const JOINT_PARTS = {
  A: "frame on crank",
  B: "crank on coupler",
  C: "coupler on rocker",
  E: "frame on rocker",
  D_DG: "coupler on bar DG",
  D_DI: "coupler on bar DI",
  G: "bar DG on femur",
  F: "frame on femur (hip)",
  H: "femur on tibia (knee)",
  I: "bar DI on tibia",
};
const LIMIT_WORDS = {
  rated_torque_nm: ["Rated torque", "N m", "both legs' RMS drive torque"],
  peak_torque_nm: ["Peak torque", "N m", "both legs' peak drive torque"],
  top_speed_rpm: ["Top speed", "rpm", "the motor speed"],
};

const legName = (side) => `${side[0].toUpperCase()}${side.slice(1)} leg`;

/**
 * The section, given the view's data (`fit`: the stored fit). `owned` collects the plots (to
 * destroy with the view), `markers` those whose marker follows the linkage.
 */
export function dynamicsSection({ fit }, owned, markers) {
  const result = fit.result.fit;
  const section = h("section", { class: "fit-dynamics", id: "dynamics", "aria-labelledby": "dynamics-title" },
    h("h2", { id: "dynamics-title", text: "What the motor must deliver" }));
  const dynamics = result.dynamics;
  if (!dynamics) {
    const why = result.dynamics_unavailable;
    section.append(h("p", { id: "dynamics-unavailable", role: "note", text: why ? why.message : "This fit was made before exofit computed the dynamics: run the fit again to see them." }));
    if (result.motor_limits) section.append(limitsPart(result.motor_limits, result));
    return section;
  }
  section.append(h("p", { class: "unloaded-leg", id: "dynamics-note", text: dynamics.note }));
  section.append(h("p", { class: "muted", text: `Body mass ${fmt(dynamics.body_mass_kg, 1)} kg; crank at ${fmt(result.motor_rpm, 1)} rpm (the patient's cadence).` }));

  const grid = h("div", { class: "plot-grid" });
  section.append(grid);
  const motorLabel = `Motor, both legs (over the ${dynamics.motor.cycle_of} leg's cycle)`;
  for (const [key, title, unit, ofSample, motorValues] of [
    ["torque", "Drive torque at the crank", "N m", (s) => s.drive_torque_nm, dynamics.motor.drive_torque_nm],
    ["power", "Motor power", "W", (s) => s.power_w, dynamics.motor.power_w],
  ]) {
    const box = h("div", { class: "fit-plot" });
    grid.append(box);
    const lines = dynamics.legs.map((leg) => ({ label: `${legName(leg.side)} alone`, values: leg.samples.map(ofSample), side: leg.side }));
    lines.push({ label: motorLabel, values: motorValues, side: "none", dash: true });
    const plot = cyclePlot(box, { id: `fit-${key}`, title: `${title} (unloaded leg)`, headingLevel: 3, yLabel: `${title} (${unit})`, unit: ` ${unit}`, bands: [], lines, cycles: [] });
    owned.push(plot);
    markers.push(plot);
  }
  section.append(h("div", { class: "table-scroll" }, summaryTable(dynamics)), h("div", { class: "table-scroll joint-loads" }, jointTable(dynamics)));
  if (result.motor_limits) section.append(limitsPart(result.motor_limits, result));
  return section;
}

// Peaks, RMS and work per cycle: each leg alone and the motor with both.
function summaryTable(dynamics) {
  const rows = dynamics.legs.map((leg) => ({
    name: `${legName(leg.side)} alone`,
    peak: leg.summary.peak_drive_torque_nm,
    at: leg.summary.peak_drive_torque_crank_deg,
    rms: leg.summary.rms_drive_torque_nm,
    power: leg.summary.peak_power_w,
    positive: leg.summary.positive_work_j,
    negative: leg.summary.negative_work_j,
    key: leg.side,
  }));
  const m = dynamics.motor;
  rows.push({ name: "Motor, both legs", peak: m.peak_drive_torque_nm, at: m.peak_drive_torque_crank_deg, rms: m.rms_drive_torque_nm, power: m.peak_power_w, positive: m.positive_work_j, negative: m.negative_work_j, key: "motor" });
  return h("table", { id: "dynamics-summary", class: "match-table" },
    h("caption", { text: "Over one gait cycle (unloaded leg)" }),
    h("thead", {}, h("tr", {}, ["", "Peak drive torque", "at motor angle", "RMS drive torque", "Peak power", "Work in", "Work back"].map((t) => h("th", { scope: "col", text: t })))),
    h("tbody", {}, rows.map((r) => h("tr", { dataset: { row: r.key } },
      h("th", { scope: "row", text: r.name }),
      h("td", { dataset: { figure: "peak_drive_torque_nm" }, text: `${fmt(r.peak, 3)} N m` }),
      h("td", { text: `${fmt(r.at, 1)}°` }),
      h("td", { dataset: { figure: "rms_drive_torque_nm" }, text: `${fmt(r.rms, 3)} N m` }),
      h("td", { dataset: { figure: "peak_power_w" }, text: `${fmt(r.power, 2)} W` }),
      h("td", { text: `${fmt(r.positive, 2)} J` }),
      h("td", { text: `${fmt(r.negative, 2)} J` })))));
}

// The largest force each joint carries over the cycle, per leg, and where.
function jointTable(dynamics) {
  return h("table", { id: "joint-loads", class: "match-table" },
    h("caption", { text: "Largest force at each joint over the cycle (unloaded leg)" }),
    h("thead", {}, h("tr", {}, h("th", { scope: "col", text: "Joint" }), h("th", { scope: "col", text: "Between" }),
      dynamics.legs.map((leg) => h("th", { scope: "col", text: `${legName(leg.side)}: force (at motor angle)` })))),
    h("tbody", {}, JOINT_ORDER.map((joint) => h("tr", { dataset: { joint } },
      h("th", { scope: "row", text: joint.replace("_", " ") }),
      h("td", { text: JOINT_PARTS[joint] }),
      dynamics.legs.map((leg) => h("td", { dataset: { side: leg.side }, text: `${fmt(leg.summary.max_joint_force_n[joint], 1)} N (${fmt(leg.summary.max_joint_force_crank_deg[joint], 0)}°)` }))))));
}

// The profile's motor limits: each given one against what the fit needs.
function limitsPart(check, result) {
  const motor = result.dynamics?.motor;
  const needed = { rated_torque_nm: motor?.rms_drive_torque_nm, peak_torque_nm: motor?.peak_drive_torque_nm, top_speed_rpm: result.motor_rpm };
  const exceeded = new Map(check.exceeded.map((e) => [e.limit, e]));
  const items = Object.entries(LIMIT_WORDS)
    .filter(([key]) => typeof check.limits[key] === "number")
    .map(([key, [name, unit, against]]) => {
      const over = exceeded.get(key);
      const unchecked = check.unchecked.includes(key);
      const status = over ? "exceeded" : unchecked ? "not checked" : "within";
      const need = over ? over.needed : needed[key];
      const text = unchecked
        ? `${name} ${fmt(check.limits[key], 2)} ${unit}: not checked (the torques need the body mass).`
        : `${name} ${fmt(check.limits[key], 2)} ${unit} against ${against} ${fmt(need, 2)} ${unit}: ${over ? "EXCEEDED" : "within"}.`;
      return h("li", { class: `limit-${status.replace(" ", "-")}`, dataset: { limit: key, status }, text });
    });
  return h("div", { id: "motor-limits" },
    h("h3", { text: "The motor's limits (from the device profile)" }),
    check.exceeded.length ? h("p", { class: "limit-warning", role: "alert", text: "This fit needs more than the motor's limits allow: see below and the notes." }) : null,
    h("ul", {}, items));
}
