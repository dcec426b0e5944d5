// A viewer (tests/browser/run adds one: reads the clinic's data, may not change it or run the
// simulation): the patient and recording views offer no form that would write, a refused write
// is explained in the API's words, and the fit view still shows the fit, with the API's refusal
// of the simulation where the linkage would be.
import assert from "node:assert/strict";
import { test } from "node:test";
import { csrfHeaders, demoData, plotData, signIn, useBrowser, VIEWER_PASSWORD, withPage } from "./lib/harness.mjs";

useBrowser();

test("a viewer sees patients, recordings and fits, no form that writes, and why the linkage is not drawn", (t) =>
  withPage(t, async (page) => {
    await signIn(page, { name: "viewer", password: VIEWER_PASSWORD });
    const { patient, recording, fit } = await demoData(page);

    await page.locator("ul#patient-list").getByRole("link", { name: patient.identifier }).waitFor();
    assert.equal(await page.getByRole("button", { name: "New patient", exact: true }).count(), 0, 'no "New patient" for a viewer');

    await page.goto(`/#/patients/${patient.id}`);
    await page.locator("section.session").first().waitFor();
    for (const name of ["Edit patient", "Add session", "Upload"]) {
      assert.equal(await page.getByRole("button", { name, exact: true }).count(), 0, `no "${name}" for a viewer`);
    }

    await page.goto(`/#/recordings/${recording.id}`);
    await plotData(page, "cycles-hip");
    assert.equal(await page.getByRole("button", { name: "Run fit", exact: true }).count(), 0, `no "Run fit" for a viewer`);

    // The fit view: curves and setting as for anyone; the simulation is the API's to refuse.
    const refused = await page.request.post("/api/v1/simulate", { headers: await csrfHeaders(page.context()), data: {} });
    assert.equal(refused.status(), 403, "the API refuses a viewer's simulation");
    const problem = await refused.json();
    await page.goto(`/#/fits/${fit.id}`);
    await plotData(page, "fit-hip");
    await page.locator("#setting-checklist li").first().waitFor();
    await page.locator("#linkage").getByText(problem.detail, { exact: false }).first().waitFor();
  }));
