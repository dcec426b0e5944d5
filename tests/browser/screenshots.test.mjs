// Screenshots of the patient view and the fit view of the demo data, at 1280x800 (a clinic's
// desktop) and 768x1024 (a tablet in portrait), into target/browser-screenshots/ (look at them;
// one is in the README). Each view is checked to have loaded its data before the shot, and to
// fit its width (no sideways scrolling).
import assert from "node:assert/strict";
import { test } from "node:test";
import { demoData, plotData, screenshot, signIn, useBrowser, withPage } from "./lib/harness.mjs";

useBrowser();

for (const viewport of [{ width: 1280, height: 800 }, { width: 768, height: 1024 }]) {
  const size = `${viewport.width}x${viewport.height}`;
  test(`screenshots of the patient view and the fit view at ${size}`, (t) =>
    withPage(
      t,
      async (page) => {
        await signIn(page);
        const { patient, fit } = await demoData(page);

        await page.goto(`/#/patients/${patient.id}`);
        await page.locator("section.session").first().waitFor();
        await page.getByText(patient.identifier, { exact: false }).first().waitFor();
        await assertNoSidewaysScroll(page, `patient view at ${size}`);
        await screenshot(page, `patient-view-${size}`);
        await screenshot(page, `patient-view-${size}-full`, { fullPage: true });

        await page.goto(`/#/fits/${fit.id}`);
        await page.locator("#setting-checklist li").first().waitFor();
        await plotData(page, "fit-hip");
        await plotData(page, "fit-knee");
        await page.waitForFunction(() => Boolean(window.exofit?.linkage?.joints));
        await assertNoSidewaysScroll(page, `fit view at ${size}`);
        await screenshot(page, `fit-view-${size}`);
        await screenshot(page, `fit-view-${size}-full`, { fullPage: true });
      },
      { viewport },
    ));
}

async function assertNoSidewaysScroll(page, what) {
  const { scrollWidth, clientWidth } = await page.evaluate(() => ({
    scrollWidth: document.documentElement.scrollWidth,
    clientWidth: document.documentElement.clientWidth,
  }));
  assert.ok(scrollWidth <= clientWidth + 1, `${what}: the page is ${scrollWidth} px wide in a ${clientWidth} px window`);
}
