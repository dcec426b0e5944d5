// The linkage drawing of the fit view: one leg's seven-link mechanism (MECHANISM.md) drawn as SVG
// at every crank angle of a POST /simulate sweep, animated through the gait cycle, with a
// play/pause button, a slider to scrub, the foot path traced and the current % of the cycle and
// crank angle as text. It tells its caller (the curves' marker) and the browser tests
// (window.exofit.linkage) where it is on every frame.
import { api } from "./api.js";
import { crankAtPercent, cycleSeconds, poseAt } from "./linkage-math.js";

export { crankAtPercent, percentAtCrank, poseAt } from "./linkage-math.js";

const SVG = "http://www.w3.org/2000/svg";
// The drawing's own units: a fixed box the mechanism is scaled into, so that the stroke widths
// and font sizes of linkage.css mean the same whatever the leg's dimensions. The whole leg goes
// on the left; the crank, rocker and coupler (a few centimetres against the leg's 80) go, magnified,
// in an inset on the right, where their joints can be told apart.
const VIEW_W = 640;
const VIEW_H = 600;
const MAIN_BOX = { x0: 30, y0: 34, x1: 350, y1: 570 };
const INSET_BOX = { x0: 372, y0: 60, x1: 628, y1: 340 };

// Every link of MECHANISM.md by its joints, in drawing order (the leg last, on top).
const LINKS = [
  { name: "crank 1 (AB)", from: "A", to: "B", kind: "crank" },
  { name: "rocker 2 (EC)", from: "E", to: "C", kind: "rocker" },
  { name: "coupler 3 (BCD)", from: "B", to: "D", kind: "coupler" },
  { name: "link 4 (DG)", from: "D", to: "G", kind: "bar" },
  { name: "link 5 (DI)", from: "D", to: "I", kind: "bar" },
  { name: "femur 7 (FH)", from: "F", to: "H", kind: "leg" },
  { name: "tibia 6 (HM)", from: "H", to: "M", kind: "leg" },
];
const FIXED = ["A", "E", "F"];
const MOVING = ["B", "C", "D", "G", "H", "I", "M"];
const FOUR_BAR = ["A", "B", "C", "D", "E"];
// Where each joint's letter sits, in drawing units from the joint; "radial": along the crank, out
// from A (B turns). In the whole leg: the leg's joints to the left (the walking side), and B
// and C left to the inset, where they do not overlap A.
const MAIN_LABELS = {
  A: [14, 12], D: [10, 14], E: [-8, -12],
  F: [-16, -4], G: [-16, 4], H: [-18, 4], I: [-16, 4], M: [-18, 12],
};
const INSET_LABELS = { A: [18, 10], B: "radial", C: [12, 14], D: [14, 8], E: [-12, -12] };
const SPEEDS = [
  { value: "1", label: "Real time" },
  { value: "0.5", label: "Half speed" },
  { value: "0.25", label: "Quarter speed" },
];

let counter = 0;

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (key === "text") node.textContent = value;
    else if (key === "class") node.className = value;
    else node.setAttribute(key, value);
  }
  node.append(...children);
  return node;
}

function svg(tag, attrs = {}, parent = null) {
  const node = document.createElementNS(SVG, tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (key === "text") node.textContent = value;
    else node.setAttribute(key, value);
  }
  if (parent) parent.append(node);
  return node;
}

function problemText(error) {
  const p = error && error.problem;
  const detail = (p && (p.detail || p.title)) || (error && error.message) || String(error);
  const status = error && error.status ? " (" + error.status + ")" : "";
  return "The linkage could not be drawn" + status + ": " + detail;
}

// The map from mechanism millimetres (y up) to drawing units (y down) that fits `points` into
// `box`, centred. Fitted to everything the leg reaches over the whole turn, so the picture does not
// move or rescale while it animates.
function makeFrame(points, box) {
  let minX = Infinity, maxX = -Infinity, minY = Infinity, maxY = -Infinity;
  for (const [x, y] of points) {
    minX = Math.min(minX, x); maxX = Math.max(maxX, x);
    minY = Math.min(minY, y); maxY = Math.max(maxY, y);
  }
  const width = box.x1 - box.x0, height = box.y1 - box.y0;
  const scale = Math.min(width / (maxX - minX || 1), height / (maxY - minY || 1));
  const offX = box.x0 + (width - (maxX - minX) * scale) / 2;
  const offY = box.y0 + (height - (maxY - minY) * scale) / 2;
  const x = (mmX) => offX + (mmX - minX) * scale;
  const y = (mmY) => offY + (maxY - mmY) * scale;
  return { scale, x, y, bounds: { minX, maxX, minY, maxY }, X: (p) => x(p[0]).toFixed(2), Y: (p) => y(p[1]).toFixed(2) };
}

// One picture of the mechanism in `parent` through `frame`: the given links, joints and letters.
// Returns update(at), which moves it to the joint positions `at` ({name: [x_mm, y_mm]}).
function scene(parent, frame, { links, joints, labels, fixed, geometry }) {
  const { X, Y } = frame;
  svg("circle", {
    class: "linkage-crank-path", cx: X(fixed.A), cy: Y(fixed.A), r: (geometry.AB * frame.scale).toFixed(2),
  }, parent);
  for (const name of FIXED.filter((j) => joints.includes(j))) {
    const cx = frame.x(fixed[name][0]), cy = frame.y(fixed[name][1]);
    // The ground symbol: a small triangle on a hatched base; the hip's hangs from above (the
    // frame is strapped to the pelvis), the others stand below their pivot.
    const s = name === "F" ? -1 : 1;
    svg("path", {
      class: "linkage-ground",
      d: `M${cx.toFixed(2)} ${cy.toFixed(2)} l-8 ${14 * s} h16 z M${(cx - 11).toFixed(2)} ${(cy + 14 * s).toFixed(2)} h22` +
        [0, 1, 2, 3].map((i) => ` M${(cx - 9 + 6 * i).toFixed(2)} ${(cy + 14 * s).toFixed(2)} l-4 ${5 * s}`).join(""),
    }, parent);
  }
  const lines = links.map((link) => [link, svg("line", { class: "linkage-link linkage-" + link.kind, "data-link": link.from + link.to }, parent)]);
  const dots = joints.map((name) => [name, svg("circle", {
    class: FIXED.includes(name) ? "linkage-joint linkage-fixed" : "linkage-joint", r: name === "M" ? 6 : 4.5, "data-joint": name,
  }, parent)]);
  const letters = Object.keys(labels).map((name) => [name, svg("text", { class: "linkage-label", "text-anchor": "middle", text: name }, parent)]);
  return function update(at) {
    for (const [link, line] of lines) {
      line.setAttribute("x1", X(at[link.from])); line.setAttribute("y1", Y(at[link.from]));
      line.setAttribute("x2", X(at[link.to])); line.setAttribute("y2", Y(at[link.to]));
    }
    for (const [name, dot] of dots) {
      dot.setAttribute("cx", X(at[name]));
      dot.setAttribute("cy", Y(at[name]));
    }
    // B's letter goes outside the crank circle, along A->B (drawing y is down).
    const ab = [at.B[0] - at.A[0], at.B[1] - at.A[1]];
    const abLength = Math.hypot(ab[0], ab[1]) || 1;
    for (const [name, text] of letters) {
      const [dx, dy] = labels[name] === "radial" ? [(ab[0] / abLength) * 14, (-ab[1] / abLength) * 14 + 2] : labels[name];
      text.setAttribute("x", (frame.x(at[name][0]) + dx).toFixed(2));
      text.setAttribute("y", (frame.y(at[name][1]) + dy).toFixed(2));
    }
  };
}

/**
 * Draws one leg's linkage in `container` (appended to it; destroy() removes it again).
 * options: geometry (the fit leg's 14 dimensions), side, phaseDeg (the leg's phi1 at heel strike),
 * crankSpeedRadS (negative: clockwise), footPathMm (101 points; the swept M when absent),
 * onChange({percent, crankDeg, motorDeg}) on every frame and slider move (crankDeg: this leg's
 * phi1; motorDeg: the motor's), and optionally id (key in window.exofit.linkages), title,
 * autoplay (default true; never under prefers-reduced-motion), signal (aborts the request).
 * Resolves to {play, pause, setPercent(p), destroy, error}; never rejects: an API error is shown
 * in the container as text and returned as `error` (its problem), the methods then doing nothing.
 */
export async function linkageView(container, options) {
  const { geometry, side, phaseDeg, crankSpeedRadS, footPathMm = null, onChange = null } = options;
  const n = ++counter;
  const id = options.id || "linkage-" + side + "-" + n;
  const sideName = side === "right" ? "Right" : "Left";
  const root = el("figure", { class: "linkage", "data-side": side });
  root.append(el("figcaption", { class: "linkage-title", text: options.title || sideName + " leg: the linkage at the fitted setting" }));
  const status = el("p", { class: "linkage-status", role: "status", text: "Simulating the linkage…" });
  root.append(status);
  container.append(root);

  const inert = (problem) => ({ play() {}, pause() {}, setPercent() {}, destroy() { root.remove(); }, error: problem });
  let sweep;
  try {
    sweep = await api("POST", "/simulate", {
      json: { geometry, side, samples: 360, crank_speed: crankSpeedRadS || null },
      signal: options.signal,
    });
  } catch (error) {
    if (error && error.name === "AbortError") { // the caller left: nothing to show
      root.remove();
      return inert(null);
    }
    status.textContent = problemText(error);
    status.className = "linkage-status linkage-error";
    status.setAttribute("role", "alert");
    return inert((error && error.problem) || { detail: String(error && error.message) });
  }
  // The page moved on while the sweep was on its way (the container was emptied or removed):
  // neither register nor animate a drawing nobody sees.
  if (!root.isConnected) return inert(null);
  status.remove();

  const samples = sweep.samples;
  // Without a crank speed the service swept at its default; animate at that one.
  const omega = crankSpeedRadS || sweep.crank_speed_rad_s || -2;
  const leg = { phaseDeg, crankSpeedRadS: omega, side };
  const fixed = { A: [geometry.Ax, geometry.Ay], E: [geometry.Ex, geometry.Ey], F: [0, 0] };
  const footPath = footPathMm && footPathMm.length > 1 ? footPathMm : samples.map((s) => s.joints.M);
  const all = (names) => samples.flatMap((s) => names.filter((j) => !FIXED.includes(j)).map((j) => s.joints[j]))
    .concat(names.filter((j) => FIXED.includes(j)).map((j) => fixed[j]));
  const frame = makeFrame([...all([...FIXED, ...MOVING]), ...footPath], MAIN_BOX);
  const { X, Y } = frame;

  // --- the drawing -------------------------------------------------------------------------
  const titleId = id + "-title";
  const drawing = svg("svg", {
    class: "linkage-svg", viewBox: "0 0 " + VIEW_W + " " + VIEW_H,
    role: "img", "aria-labelledby": titleId,
  });
  svg("title", {
    id: titleId,
    text: sideName + " leg linkage: motor crank AB at A, rocker EC at E, coupler B-C-D, bars DG and DI " +
      "onto the exoskeleton's femur F-H and tibia H-M (drawn thick as the leg), and the path of the foot point M; " +
      "the crank, rocker and coupler again, magnified, on the right.",
  }, drawing);
  svg("text", { class: "linkage-direction", x: INSET_BOX.x0, y: INSET_BOX.y0 - 14, text: "← walking direction" }, drawing);
  // A 100 mm scale bar, bottom left.
  const bar = 100 * frame.scale;
  svg("path", { class: "linkage-scale", d: `M8 ${VIEW_H - 12} h${bar.toFixed(2)} M8 ${VIEW_H - 17} v10 M${(8 + bar).toFixed(2)} ${VIEW_H - 17} v10` }, drawing);
  svg("text", { class: "linkage-scale-label", x: 8, y: VIEW_H - 20, text: "100 mm" }, drawing);

  svg("polygon", { class: "linkage-foot-path", points: footPath.map((p) => X(p) + "," + Y(p)).join(" ") }, drawing);
  // Heel strike (0 % of the cycle) on the foot path.
  const heel = footPath[0];
  svg("rect", { class: "linkage-heel-strike", x: (frame.x(heel[0]) - 7).toFixed(2), y: (frame.y(heel[1]) - 7).toFixed(2), width: 14, height: 14 }, drawing);
  const updateMain = scene(drawing, frame, { links: LINKS, joints: [...FIXED, ...MOVING], labels: MAIN_LABELS, fixed, geometry });

  // The inset: the four-bar over the whole turn, magnified; the bars to G and I cut at its edge.
  const insetFrame = makeFrame(all(FOUR_BAR), {
    x0: INSET_BOX.x0 + 26, y0: INSET_BOX.y0 + 30, x1: INSET_BOX.x1 - 26, y1: INSET_BOX.y1 - 24,
  });
  const magnification = insetFrame.scale / frame.scale;
  const bnd = insetFrame.bounds;
  const pad = 26 / insetFrame.scale; // the inset's margin, in mm
  // Where the inset is in the whole leg: a dotted box.
  svg("rect", {
    class: "linkage-inset-marker",
    x: frame.x(bnd.minX - pad).toFixed(2), y: frame.y(bnd.maxY + pad).toFixed(2),
    width: ((bnd.maxX - bnd.minX + 2 * pad) * frame.scale).toFixed(2), height: ((bnd.maxY - bnd.minY + 2 * pad) * frame.scale).toFixed(2),
  }, drawing);
  const clipId = id + "-inset-clip";
  const clip = svg("clipPath", { id: clipId }, svg("defs", {}, drawing));
  const box = { x: INSET_BOX.x0, y: INSET_BOX.y0, width: INSET_BOX.x1 - INSET_BOX.x0, height: INSET_BOX.y1 - INSET_BOX.y0 };
  svg("rect", box, clip);
  svg("rect", { ...box, class: "linkage-inset" }, drawing);
  svg("text", {
    class: "linkage-inset-title", x: INSET_BOX.x0 + 8, y: INSET_BOX.y0 + 18,
    text: "Crank, rocker, coupler ×" + magnification.toFixed(1),
  }, drawing);
  const inset = svg("g", { "clip-path": "url(#" + clipId + ")" }, drawing);
  const updateInset = scene(inset, insetFrame, {
    links: LINKS.filter((l) => l.kind !== "leg"), joints: FOUR_BAR, labels: INSET_LABELS, fixed, geometry,
  });
  root.append(drawing);

  // --- the controls ------------------------------------------------------------------------
  const sliderId = id + "-slider";
  const speedId = id + "-speed";
  const playButton = el("button", { type: "button", class: "linkage-play", text: "Play" });
  const slider = el("input", { type: "range", id: sliderId, min: "0", max: "100", step: "1", value: "0", class: "linkage-slider" });
  const speed = el("select", { id: speedId, class: "linkage-speed" });
  const seconds = cycleSeconds(omega);
  for (const s of SPEEDS) {
    const perCycle = seconds / Number(s.value);
    speed.append(el("option", { value: s.value, text: s.label + " (" + perCycle.toFixed(2) + " s per cycle)" }));
  }
  const readout = el("span", { class: "linkage-readout" });
  root.append(
    el("div", { class: "linkage-controls" },
      el("div", { class: "linkage-row" }, playButton, readout),
      el("label", { for: sliderId, class: "linkage-slider-label", text: "Crank angle, as % of gait cycle" }),
      slider,
      el("div", { class: "linkage-row" },
        el("label", { for: speedId, class: "linkage-speed-label", text: "Speed" }),
        speed)),
    el("p", {
      class: "linkage-legend",
      text: "Thick: the exoskeleton's femur F–H and tibia H–M, strapped to the thigh and shank. Dashed: the path of the foot " +
        "point M; the square marks heel strike (0 %). Fixed pivots A (motor), E and F (hip) are drawn on ground symbols. " +
        "Crank angle: this leg's crank AB from the horizontal pointing back, counter-clockwise; it turns " +
        (omega < 0 ? "clockwise" : "counter-clockwise") + " as the leg walks.",
    }),
  );

  // --- state, drawing a pose, the animation --------------------------------------------------
  const state = { percent: 0, crankDeg: 0, motorDeg: 0, hipDeg: 0, kneeDeg: 0, joints: {}, playing: false, side };
  let speedFactor = 1;
  let rafId = 0;
  let lastTime = null;
  let destroyed = false;

  function draw() {
    const { legDeg, motorDeg } = crankAtPercent(state.percent, leg);
    const pose = poseAt(samples, motorDeg);
    const at = { ...fixed, ...pose.joints };
    updateMain(at);
    updateInset(at);
    const pct = state.percent.toFixed(1);
    const crank = legDeg.toFixed(1);
    readout.textContent = pct + " % of the gait cycle · crank angle " + crank + "° · hip " +
      pose.hip.toFixed(1) + "° · knee " + pose.knee.toFixed(1) + "°";
    slider.value = String(Math.round(state.percent));
    slider.setAttribute("aria-valuetext", pct + " % of the gait cycle, crank angle " + crank + " degrees");

    state.crankDeg = legDeg;
    state.motorDeg = motorDeg;
    state.hipDeg = pose.hip;
    state.kneeDeg = pose.knee;
    state.joints = {};
    for (const name of [...FIXED, ...MOVING]) state.joints[name] = [at[name][0], at[name][1]];
    if (onChange) {
      try {
        onChange({ percent: state.percent, crankDeg: legDeg, motorDeg });
      } catch (error) {
        console.error("linkage onChange", error); // the caller's bug must not stop the animation
      }
    }
  }

  function tick(now) {
    rafId = 0;
    if (!state.playing || destroyed) return;
    if (lastTime !== null) {
      // Real time: one gait cycle per crank turn at the fit's crank speed (scaled by the speed
      // chosen). A long gap (a tab back from the background) is capped so the leg does not leap.
      const dt = Math.min(now - lastTime, 250) / 1000;
      state.percent = (state.percent + (dt / seconds) * speedFactor * 100) % 100;
      draw();
    }
    lastTime = now;
    rafId = requestAnimationFrame(tick);
  }

  function play() {
    if (destroyed || state.playing) return;
    state.playing = true;
    playButton.textContent = "Pause";
    lastTime = null;
    rafId = requestAnimationFrame(tick);
  }

  function pause() {
    if (!state.playing) return;
    state.playing = false;
    playButton.textContent = "Play";
    if (rafId) cancelAnimationFrame(rafId);
    rafId = 0;
  }

  function setPercent(p) {
    if (destroyed) return;
    const value = Number(p);
    if (!Number.isFinite(value)) return;
    state.percent = Math.min(100, Math.max(0, value));
    draw();
  }

  playButton.addEventListener("click", () => (state.playing ? pause() : play()));
  // Scrubbing takes the leg from the animation: the user is choosing the pose.
  slider.addEventListener("input", () => {
    pause();
    setPercent(slider.value);
  });
  speed.addEventListener("change", () => {
    speedFactor = Number(speed.value) || 1;
  });

  // The registry the browser tests read: window.exofit.linkage is the newest view,
  // window.exofit.linkages[id] every view on the page.
  const registry = (window.exofit = window.exofit || {});
  registry.linkages = registry.linkages || {};
  registry.linkages[id] = state;
  registry.linkage = state;

  draw();
  const reducedMotion = window.matchMedia && window.matchMedia("(prefers-reduced-motion: reduce)").matches;
  if (options.autoplay !== false && !reducedMotion) play();

  return {
    play,
    pause,
    setPercent,
    error: null,
    destroy() {
      destroyed = true;
      pause();
      delete registry.linkages[id];
      if (registry.linkage === state) {
        const rest = Object.values(registry.linkages);
        if (rest.length) registry.linkage = rest[rest.length - 1];
        else delete registry.linkage;
      }
      root.remove();
    },
  };
}
