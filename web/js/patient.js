// One patient: details (edited in place), sessions with their body measurements, each
// session's recordings (with upload) and each recording's fits; adding a session.

import { api, ApiError, listAll } from "./api.js";
import { h, showProblem, clearProblems, announce, problemBox, fmt } from "./dom.js";
import { field, readFields, keepDraft } from "./forms.js";
import { patientForm } from "./patients.js";
import { uploadWidget } from "./upload.js";

const SESSION_FIELDS = [
  { name: "date", label: "Date", type: "date", required: true },
  { name: "clinician", label: "Clinician" },
  { name: "height_m", label: "Height (m)", type: "number", step: "any", min: 0.5, max: 2.5, hint: "This visit's, if it differs" },
  { name: "mass_kg", label: "Mass (kg)", type: "number", step: "any", min: 10, max: 300 },
  { name: "thigh_mm", label: "Thigh length (mm)", type: "number", step: "any", min: 150, max: 700 },
  { name: "shank_mm", label: "Shank length (mm)", type: "number", step: "any", min: 150, max: 700 },
  { name: "notes", label: "Notes", type: "textarea" },
];

function measurements(record) {
  const parts = [
    record.height_m != null && `height ${fmt(record.height_m, 2)} m`,
    record.mass_kg != null && `mass ${fmt(record.mass_kg, 1)} kg`,
    record.thigh_mm != null && `thigh ${fmt(record.thigh_mm, 0)} mm`,
    record.shank_mm != null && `shank ${fmt(record.shank_mm, 0)} mm`,
  ].filter(Boolean);
  return parts.length ? parts.join(", ") : "no measurements of its own (the patient's apply)";
}

function sessionForm(patientId, added) {
  const form = h(
    "form",
    { class: "card form-grid", novalidate: true, "aria-label": "New session" },
    h("h3", { text: "Add a session" }),
    h("p", { class: "field-error", "data-error-for": "_form", role: "alert", hidden: true }),
    SESSION_FIELDS.map((spec) => field({ ...spec, idPrefix: "session" }, spec.name === "date" ? new Date().toISOString().slice(0, 10) : null)),
    h("div", { class: "actions" }, h("button", { type: "submit", class: "primary", text: "Add session" })),
  );
  const draft = keepDraft(form, `new-session:${patientId}`);
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    clearProblems(form);
    const button = form.querySelector("button[type=submit]");
    button.disabled = true;
    try {
      const session = await api("POST", `/patients/${encodeURIComponent(patientId)}/sessions`, { json: readFields(form, SESSION_FIELDS, { omitEmpty: true }) });
      draft.clear();
      announce(`Session of ${session.date} added`);
      added(session);
    } catch (error) {
      showProblem(form, error instanceof ApiError ? error.problem : { detail: String(error) });
    } finally {
      button.disabled = false;
    }
  });
  return form;
}

async function fitsOf(recording) {
  const fits = await listAll(`/recordings/${encodeURIComponent(recording.id)}/fits`);
  if (!fits.length) return h("p", { class: "muted", text: "No fit yet." });
  return h(
    "ul",
    { class: "item-list fits" },
    fits.map((fit) => {
      const request = fit.request.resolved;
      const side = request.side || "auto";
      const profile = fit.request.profile_id || request.profile?.name || "inline profile";
      return h("li", {}, h("a", { href: `#/fits/${encodeURIComponent(fit.id)}`, text: `Fit of ${new Date(fit.created_at).toLocaleString()}` }), h("span", { class: "muted", text: ` legs: ${side}, profile: ${profile}` }));
    }),
  );
}

async function sessionSection(session, navigate, canWrite) {
  const recordings = await listAll(`/sessions/${encodeURIComponent(session.id)}/recordings`);
  const items = await Promise.all(
    recordings.map(async (recording) =>
      h(
        "li",
        { class: "recording", dataset: { recordingId: recording.id } },
        h("a", { href: `#/recordings/${encodeURIComponent(recording.id)}`, text: recording.file_name }),
        h("span", { class: "muted", text: ` ${Math.ceil(recording.size_bytes / 1024)} KiB, uploaded ${new Date(recording.created_at).toLocaleString()}` }),
        await fitsOf(recording),
      ),
    ),
  );
  return h(
    "section",
    { class: "session card", dataset: { sessionId: session.id }, "aria-label": `Session of ${session.date}` },
    h("h3", { text: `Session of ${session.date}` }),
    h("p", { class: "muted", text: [session.clinician && `clinician ${session.clinician}`, measurements(session)].filter(Boolean).join("; ") }),
    session.notes && h("p", { text: session.notes }),
    h("h4", { text: "Recordings" }),
    items.length ? h("ul", { class: "item-list" }, items) : h("p", { class: "muted", text: "No recording yet." }),
    canWrite && uploadWidget({ sessionId: session.id, uploaded: (recording) => navigate(`#/recordings/${encodeURIComponent(recording.id)}`) }),
  );
}

export async function renderPatient(container, { patientId, navigate, me }) {
  const canWrite = me.role !== "viewer";
  let patient = await api("GET", `/patients/${encodeURIComponent(patientId)}`);
  const details = h("div");
  const sessionsSlot = h("div", { id: "sessions" });

  function showDetails() {
    const editButton = h("button", { type: "button", text: "Edit patient", "aria-expanded": "false" });
    details.replaceChildren(
      h("div", { class: "title-row" }, h("h1", { text: patient.identifier }), canWrite && editButton),
      h(
        "dl",
        { class: "facts" },
        [
          ["Display name", patient.display_name || "—"],
          ["Birth year", patient.birth_year ?? "—"],
          ["Sex", patient.sex || "—"],
          ["Height", patient.height_m != null ? `${fmt(patient.height_m, 2)} m` : "—"],
          ["Mass", patient.mass_kg != null ? `${fmt(patient.mass_kg, 1)} kg` : "—"],
          ["Thigh length", patient.thigh_mm != null ? `${fmt(patient.thigh_mm, 0)} mm` : "—"],
          ["Shank length", patient.shank_mm != null ? `${fmt(patient.shank_mm, 0)} mm` : "—"],
          ["Notes", patient.notes || "—"],
        ].flatMap(([term, value]) => [h("dt", { text: term }), h("dd", { text: String(value) })]),
      ),
    );
    editButton.addEventListener("click", () => {
      const form = patientForm({
        patient,
        draftKey: `edit-patient:${patient.id}`,
        save: (body) => api("PATCH", `/patients/${encodeURIComponent(patient.id)}`, { json: body, headers: { "If-Match": `"${patient.version}"` } }),
        saved: (next) => {
          patient = next;
          showDetails();
        },
      });
      const cancel = h("button", { type: "button", text: "Cancel", on: { click: () => { sessionStorage.removeItem(`exofit:draft:edit-patient:${patient.id}`); showDetails(); } } });
      form.querySelector(".actions").append(cancel);
      details.replaceChildren(h("h1", { text: `Edit ${patient.identifier}` }), form);
      form.querySelector("input").focus();
    });
    if (sessionStorage.getItem(`exofit:draft:edit-patient:${patient.id}`)) editButton.click();
  }

  async function loadSessions() {
    try {
      const sessions = await listAll(`/patients/${encodeURIComponent(patientId)}/sessions`);
      const sections = await Promise.all(sessions.map((s) => sessionSection(s, navigate, canWrite)));
      sessionsSlot.replaceChildren(
        h("h2", { text: "Sessions" }),
        ...(sections.length ? sections : [h("p", { class: "muted", text: "No session yet: add one to upload a recording." })]),
        canWrite && sessionForm(patientId, loadSessions),
      );
    } catch (error) {
      sessionsSlot.replaceChildren(problemBox(error));
    }
  }

  showDetails();
  container.append(h("p", {}, h("a", { href: "#/patients", text: "← All patients" })), details, sessionsSlot);
  await loadSessions();
}
