// Signing in and out through the page: the demo clinician's name in the header, the patients
// list from the API, a wrong password explained with the API's own words, and signing out.
import assert from "node:assert/strict";
import { test } from "node:test";
import { apiGet, DEMO_PASSWORD, eventually, signIn, useBrowser, withPage } from "./lib/harness.mjs";

useBrowser();

test("the demo clinician signs in, sees the name in the header and the clinic's patients", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const me = await apiGet(page, "/api/v1/auth/me");
    assert.equal(me.name, "demo");
    await page.getByRole("banner").getByText("demo", { exact: false }).first().waitFor();

    // The list shows every patient the API lists, as links with their identifier.
    const patients = await apiGet(page, "/patients");
    assert.ok(patients.items.length >= 1);
    const list = page.locator("ul#patient-list");
    for (const patient of patients.items) {
      await list.getByRole("link", { name: patient.identifier }).waitFor();
    }
  }));

test("before signing in, the page shows the sign-in form and no Sign out button", (t) =>
  withPage(t, async (page) => {
    await page.goto("/#/patients");
    await page.getByRole("button", { name: "Sign in", exact: true }).waitFor();
    assert.equal(
      await page.getByRole("button", { name: "Sign out", exact: true }).isVisible(),
      false,
      "a Sign out button is shown to someone not signed in",
    );
  }));

test("a wrong password shows the API's problem detail and keeps the user name", (t) =>
  withPage(t, async (page) => {
    await page.goto("/");
    const answer = page.waitForResponse((r) => r.url().endsWith("/api/v1/auth/sign-in"));
    await page.getByLabel("User name", { exact: true }).fill("demo");
    await page.getByLabel("Password", { exact: true }).fill(`${DEMO_PASSWORD}-wrong`);
    await page.getByRole("button", { name: "Sign in", exact: true }).click();
    const response = await answer;
    assert.equal(response.status(), 401);
    const problem = await response.json();
    await page.getByText(problem.detail, { exact: false }).first().waitFor();
    assert.equal(await page.getByLabel("User name", { exact: true }).inputValue(), "demo");
  }));

test("signing out ends the session and shows the sign-in view again", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    await page.getByRole("button", { name: "Sign out", exact: true }).click();
    await page.getByRole("button", { name: "Sign in", exact: true }).waitFor();
    await eventually(async () => {
      const response = await page.request.get("/api/v1/auth/me");
      assert.equal(response.status(), 401, "after sign-out the session cookie no longer works");
    });
  }));

test("signing in works by keyboard alone: the name field has the focus, Tab, Enter", (t) =>
  withPage(t, async (page) => {
    await page.goto("/#/patients");
    const name = page.getByLabel("User name", { exact: true });
    assert.ok(await name.evaluate((input) => input === document.activeElement), "the user name field has the focus");
    await page.keyboard.type("demo");
    await page.keyboard.press("Tab");
    await page.keyboard.type(DEMO_PASSWORD);
    await page.keyboard.press("Enter");
    await page.getByRole("banner").getByText("demo").first().waitFor();
    await page.locator("ul#patient-list").getByRole("link", { name: "DEMO-001" }).waitFor();
  }));
