// Nothing outside the service is loaded: every request the browser attempts to any other
// origin is recorded and aborted, while a clinician signs in and goes through the patients
// list, a patient, a recording and a fit view; the test asserts none was attempted and that
// the pages still work (their data shown, their plots and linkage drawn).
import assert from "node:assert/strict";
import { test } from "node:test";
import { demoData, ORIGIN, plotData, signIn, useBrowser, withPage } from "./lib/harness.mjs";

useBrowser();

test("with the network to everything but the service blocked, nothing else is requested and the page works", (t) => {
  const outside = [];
  const inside = [];
  return withPage(
    t,
    async (page) => {
      await signIn(page);
      const { patient, recording, fit } = await demoData(page);
      await page.locator("ul#patient-list").getByRole("link", { name: patient.identifier }).click();
      await page.locator("section.session").first().waitFor();

      await page.goto(`/#/recordings/${recording.id}`);
      await page.locator("#cadence").filter({ hasText: /\d/ }).waitFor();
      await plotData(page, "cycles-hip");

      await page.goto(`/#/fits/${fit.id}`);
      await page.locator("#setting-checklist li").first().waitFor();
      await plotData(page, "fit-hip");
      await page.waitForFunction(() => Boolean(window.exofit?.linkage?.joints?.H));
      // Let late loads (fonts, images, the animation's requests) happen before the verdict.
      await page.waitForTimeout(500);

      assert.deepEqual(outside, [], "requests to other origins were attempted");
      assert.ok(inside.some((url) => url.pathname.endsWith(".js")), "the route saw the page's own scripts");
      assert.ok(inside.some((url) => url.pathname.startsWith("/api/v1/")), "the route saw the page's API requests");
    },
    {
      setup: async (context) => {
        await context.route("**/*", (route) => {
          const url = new URL(route.request().url());
          if (url.origin === ORIGIN) {
            inside.push(url);
            return route.continue();
          }
          outside.push(route.request().url());
          return route.abort("blockedbyclient");
        });
      },
    },
  );
});
