// Patients and sessions through the page: a new patient whose height was typed in centimetres
// (the API's explanation shown next to "Height (m)", what was typed kept), a duplicate
// identifier (shown next to "Identifier"), the saved patient as the API stores it, a session
// added on the patient's view; editing a patient (an error next to its field, a typed change
// that survives a reload, the change stored).
import assert from "node:assert/strict";
import { test } from "node:test";
import {
  apiGet,
  apiCreate,
  eventually,
  signIn,
  uniqueIdentifier,
  useBrowser,
  nextAnswer,
  withPage,
} from "./lib/harness.mjs";

useBrowser();

/** Fills an input, or picks the option of a select, found by its label. */
async function setField(scope, label, value) {
  const field = scope.getByLabel(label, { exact: true });
  const tag = await field.evaluate((element) => element.tagName.toLowerCase());
  if (tag === "select") await field.selectOption(String(value));
  else await field.fill(String(value));
}

/** The error the page shows for FIELD, once it is not empty. */
async function fieldError(scope, field) {
  const error = scope.locator(`[data-error-for="${field}"]`);
  await error.filter({ hasText: /\S/ }).waitFor();
  return (await error.textContent()).trim();
}

async function openNewPatientForm(page) {
  await page.getByRole("button", { name: "New patient", exact: true }).click();
  const save = page.getByRole("button", { name: "Save patient", exact: true });
  await save.waitFor();
  return page.locator("form").filter({ has: save });
}

test("a height typed in centimetres is explained next to its field, and the patient saves once corrected", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const form = await openNewPatientForm(page);
    const identifier = uniqueIdentifier("BT");
    const typed = {
      Identifier: identifier,
      "Display name": "Browser test patient",
      "Birth year": "1980",
      Sex: "female",
      "Height (m)": "172",
      "Mass (kg)": "64",
      "Thigh length (mm)": "390",
      "Shank length (mm)": "400",
      Notes: "made by tests/browser",
    };
    for (const [label, value] of Object.entries(typed)) await setField(form, label, value);

    const rejected = await nextAnswer(page, "POST", "/api/v1/patients");
    await form.getByRole("button", { name: "Save patient", exact: true }).click();
    const response = await rejected.answer;
    assert.equal(response.status, 422);
    const problem = response.body;
    const apiError = problem.errors.find((e) => e.field === "height_m");
    assert.ok(apiError, `the API names height_m: ${JSON.stringify(problem)}`);

    // The API's own words, next to the field that caused them, and the input marked invalid.
    const shown = await fieldError(form, "height_m");
    assert.ok(shown.includes(apiError.message), `next to "Height (m)": "${shown}"; the API said "${apiError.message}"`);
    const height = form.getByLabel("Height (m)", { exact: true });
    assert.equal(await height.getAttribute("aria-invalid"), "true");
    assert.equal(await height.getAttribute("name"), "height_m");
    // A screen reader reads the error with the field: aria-describedby names the error's element.
    const errorId = await form.locator('[data-error-for="height_m"]').getAttribute("id");
    const describedBy = (await height.getAttribute("aria-describedby")) || "";
    assert.ok(errorId && describedBy.split(/\s+/).includes(errorId), `aria-describedby is "${describedBy}", the error's id "${errorId}"`);
    // Nothing typed is lost.
    for (const label of ["Identifier", "Display name", "Height (m)", "Thigh length (mm)", "Notes"]) {
      assert.equal(await form.getByLabel(label, { exact: true }).inputValue(), typed[label], `${label} kept`);
    }
    // No other field is blamed.
    assert.equal(((await form.locator('[data-error-for="identifier"]').textContent()) || "").trim(), "");

    // Corrected, it saves: the API holds what was typed, and the page opens the patient.
    await setField(form, "Height (m)", "1.72");
    const created = await nextAnswer(page, "POST", "/api/v1/patients");
    await form.getByRole("button", { name: "Save patient", exact: true }).click();
    const createdResponse = await created.answer;
    assert.equal(createdResponse.status, 201, JSON.stringify(createdResponse.body));
    const patient = createdResponse.body;
    await page.waitForURL((url) => url.hash.startsWith(`#/patients/${patient.id}`));
    const stored = await apiGet(page, `/patients/${patient.id}`);
    assert.deepEqual(
      {
        identifier: stored.identifier,
        display_name: stored.display_name,
        birth_year: stored.birth_year,
        sex: stored.sex,
        height_m: stored.height_m,
        mass_kg: stored.mass_kg,
        thigh_mm: stored.thigh_mm,
        shank_mm: stored.shank_mm,
        notes: stored.notes,
      },
      {
        identifier,
        display_name: "Browser test patient",
        birth_year: 1980,
        sex: "female",
        height_m: 1.72,
        mass_kg: 64,
        thigh_mm: 390,
        shank_mm: 400,
        notes: "made by tests/browser",
      },
    );
    await page.getByText(identifier, { exact: false }).first().waitFor();
    // A reload of a saved patient loses nothing.
    await page.reload();
    await page.getByText(identifier, { exact: false }).first().waitFor();
  }));

test("a duplicate identifier is shown next to the Identifier field", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const form = await openNewPatientForm(page);
    await setField(form, "Identifier", "DEMO-001");
    await setField(form, "Thigh length (mm)", "390");
    const rejected = await nextAnswer(page, "POST", "/api/v1/patients");
    await form.getByRole("button", { name: "Save patient", exact: true }).click();
    const response = await rejected.answer;
    assert.equal(response.status, 409);
    const problem = response.body;
    const apiError = problem.errors.find((e) => e.field === "identifier");
    assert.ok(apiError, `the API names identifier: ${JSON.stringify(problem)}`);
    const shown = await fieldError(form, "identifier");
    assert.ok(shown.includes(apiError.message), `next to "Identifier": "${shown}"; the API said "${apiError.message}"`);
    assert.equal(await form.getByLabel("Identifier", { exact: true }).getAttribute("aria-invalid"), "true");
    assert.equal(await form.getByLabel("Thigh length (mm)", { exact: true }).inputValue(), "390");
  }));

test("a session added on the patient's view is stored and listed with its upload form", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    // The patient comes from the API (this test is about the session form).
    const identifier = uniqueIdentifier("BT-S");
    const patient = await apiCreate(page, "/patients", { identifier, display_name: "Session test", thigh_mm: 380, shank_mm: 390, height_m: 1.7 });

    await page.goto(`/#/patients/${patient.id}`);
    const add = page.getByRole("button", { name: "Add session", exact: true });
    await add.waitFor();
    const form = page.locator("form").filter({ has: add });
    await setField(form, "Date", "2026-03-14");
    await setField(form, "Clinician", "Dr. Browser");
    await setField(form, "Height (m)", "1.71");
    await setField(form, "Thigh length (mm)", "385");
    await setField(form, "Notes", "first visit");
    const created = await nextAnswer(page, "POST", `/patients/${patient.id}/sessions`);
    await add.click();
    const response = await created.answer;
    assert.equal(response.status, 201, JSON.stringify(response.body));
    const session = response.body;

    const stored = (await apiGet(page, `/patients/${patient.id}/sessions`)).items;
    assert.equal(stored.length, 1);
    assert.equal(stored[0].id, session.id);
    assert.deepEqual(
      [stored[0].date, stored[0].clinician, stored[0].height_m, stored[0].thigh_mm, stored[0].notes],
      ["2026-03-14", "Dr. Browser", 1.71, 385, "first visit"],
    );
    const section = page.locator(`section.session[data-session-id="${session.id}"]`);
    await section.waitFor();
    await section.getByLabel("Recording file", { exact: true }).waitFor({ state: "attached" });
    await section.getByRole("button", { name: "Upload", exact: true }).waitFor();
  }));

test("editing a patient: an out-of-range thigh is explained at its field, a typed change survives a reload, and saves", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const patient = await apiCreate(page, "/patients", { identifier: uniqueIdentifier("BT-E"), thigh_mm: 380, shank_mm: 390 });
    await page.goto(`/#/patients/${patient.id}`);
    await page.getByRole("button", { name: "Edit patient", exact: true }).click();
    const save = page.getByRole("button", { name: "Save patient", exact: true });
    const form = page.locator("form").filter({ has: save });
    await setField(form, "Thigh length (mm)", "38");
    await setField(form, "Notes", "edited by tests/browser");

    const rejected = await nextAnswer(page, "PATCH", `/patients/${patient.id}`);
    await save.click();
    const response = await rejected.answer;
    assert.equal(response.status, 422);
    const apiError = response.body.errors.find((e) => e.field === "thigh_mm");
    assert.ok(apiError, `the API names thigh_mm: ${JSON.stringify(response.body)}`);
    const shown = await fieldError(form, "thigh_mm");
    assert.ok(shown.includes(apiError.message), `next to "Thigh length (mm)": "${shown}"; the API said "${apiError.message}"`);

    // A reload keeps what was typed (nothing saved yet).
    await page.reload();
    const again = page.locator("form").filter({ has: page.getByRole("button", { name: "Save patient", exact: true }) });
    await again.waitFor();
    assert.equal(await again.getByLabel("Thigh length (mm)", { exact: true }).inputValue(), "38");
    assert.equal(await again.getByLabel("Notes", { exact: true }).inputValue(), "edited by tests/browser");

    await setField(again, "Thigh length (mm)", "384");
    const saved = await nextAnswer(page, "PATCH", `/patients/${patient.id}`);
    await again.getByRole("button", { name: "Save patient", exact: true }).click();
    assert.equal((await saved.answer).status, 200);
    const stored = await apiGet(page, `/patients/${patient.id}`);
    assert.deepEqual([stored.thigh_mm, stored.notes, stored.version], [384, "edited by tests/browser", patient.version + 1]);
    await page.getByText("384 mm").first().waitFor();
  }));

test("searching the patients lists those whose identifier or name matches, as the API's search does", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const tag = uniqueIdentifier("BT-SEARCH");
    const first = await apiCreate(page, "/patients", { identifier: `${tag}-A`, display_name: "Searchable one" });
    const second = await apiCreate(page, "/patients", { identifier: `${tag}-B` });
    await page.reload();
    const search = page.getByLabel("Search patients", { exact: true });
    const list = page.locator("ul#patient-list");
    await search.fill(tag);
    const expected = (await apiGet(page, `/api/v1/patients?q=${encodeURIComponent(tag)}`)).items.map((p) => p.identifier);
    assert.deepEqual(expected.sort(), [first.identifier, second.identifier].sort());
    await eventually(async () => assert.deepEqual((await list.getByRole("link").allTextContents()).sort(), expected.sort()));
    // Narrower: only the first; the link opens the patient.
    await search.fill(`${tag}-A`);
    await eventually(async () => assert.deepEqual(await list.getByRole("link").allTextContents(), [first.identifier]));
    await list.getByRole("link", { name: first.identifier }).click();
    await page.getByRole("heading", { name: first.identifier, level: 1 }).waitFor();
  }));
