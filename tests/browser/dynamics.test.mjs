// The fit's dynamics on the page: the drive torque and power plotted are the API's (each leg
// alone and the motor with both legs), the summary and the joint loads are the fit's figures,
// the page says the leg is unloaded; a fit without a body mass says the dynamics need one; a
// profile's motor limits are shown against the fit, an exceeded one marked.
import assert from "node:assert/strict";
import { test } from "node:test";
import { apiCreate, assertShowsNumber, demoData, findSeries, plotData, signIn, useBrowser, withPage, nextAnswer } from "./lib/harness.mjs";

useBrowser();

const JOINTS = ["A", "B", "C", "E", "D_DG", "D_DI", "G", "F", "H", "I"];

test("the fit view plots the drive torque and power the API computed and lists the joint loads", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const { fit } = await demoData(page, "DEMO-001");
    const dynamics = fit.result.fit.dynamics;
    assert.ok(dynamics, "DEMO-001 has a body mass, so its fit carries the dynamics");
    await page.goto(`/#/fits/${fit.id}`);
    assert.equal((await page.locator("#dynamics-note").textContent()).trim(), dynamics.note);
    assert.match(dynamics.note, /unloaded leg/);

    const torque = await plotData(page, "fit-torque");
    const power = await plotData(page, "fit-power");
    for (const leg of dynamics.legs) {
      findSeries(torque, leg.samples.map((s) => s.drive_torque_nm), `${leg.side} leg's drive torque`);
      findSeries(power, leg.samples.map((s) => s.power_w), `${leg.side} leg's power`);
    }
    findSeries(torque, dynamics.motor.drive_torque_nm, "the motor's drive torque (both legs)");
    findSeries(power, dynamics.motor.power_w, "the motor's power (both legs)");
    assert.match(torque.yLabel, /N m/);
    assert.match(power.yLabel, /\(W\)/);

    const leg = dynamics.legs[0];
    const legRow = page.locator(`#dynamics-summary tr[data-row="${leg.side}"]`);
    assertShowsNumber(await legRow.locator('[data-figure="peak_drive_torque_nm"]').textContent(), leg.summary.peak_drive_torque_nm, /(-?\d+\.\d+) N m/, "peak drive torque");
    assertShowsNumber(await legRow.locator('[data-figure="rms_drive_torque_nm"]').textContent(), leg.summary.rms_drive_torque_nm, /(-?\d+\.\d+) N m/, "RMS drive torque");
    assertShowsNumber(await legRow.locator('[data-figure="peak_power_w"]').textContent(), leg.summary.peak_power_w, /(-?\d+\.\d+) W/, "peak power");
    const motorRow = page.locator('#dynamics-summary tr[data-row="motor"]');
    assertShowsNumber(await motorRow.locator('[data-figure="peak_drive_torque_nm"]').textContent(), dynamics.motor.peak_drive_torque_nm, /(-?\d+\.\d+) N m/, "motor peak");

    const rows = page.locator("#joint-loads tbody tr");
    assert.deepEqual(await rows.evaluateAll((all) => all.map((r) => r.dataset.joint)), JOINTS);
    for (const joint of JOINTS) {
      const cell = page.locator(`#joint-loads tr[data-joint="${joint}"] td[data-side="${leg.side}"]`);
      assertShowsNumber(await cell.textContent(), leg.summary.max_joint_force_n[joint], /(\d+\.\d+) N/, `largest force at ${joint}`);
    }
  }));

test("a fit without a body mass says its dynamics need one", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const { fit } = await demoData(page, "DEMO-002");
    const why = fit.result.fit.dynamics_unavailable;
    assert.equal(why?.code, "body_mass_required", JSON.stringify(why));
    await page.goto(`/#/fits/${fit.id}`);
    assert.equal((await page.locator("#dynamics-unavailable").textContent()).trim(), why.message);
    assert.equal(await page.locator("#fit-torque").count(), 0, "no torque plot without the dynamics");
  }));

test("a profile's motor limits are shown against the fit, an exceeded one marked", (t) =>
  withPage(t, async (page) => {
    await signIn(page);
    const { recording } = await demoData(page, "DEMO-001");
    // A peak torque far below what the leg needs, a top speed far above the motor speed.
    const profile = await apiCreate(page, "/profiles", { name: `small motor ${Date.now()}`, motor_limits: { peak_torque_nm: 0.01, top_speed_rpm: 1000 } });
    await page.goto(`/#/recordings/${recording.id}`);
    await page.getByLabel("Device profile", { exact: true }).selectOption(profile.id);
    const made = await nextAnswer(page, "POST", `/recordings/${recording.id}/fits`);
    await page.getByRole("button", { name: "Run fit", exact: true }).click();
    const answer = await made.answer;
    assert.equal(answer.status, 201, JSON.stringify(answer.body));
    const check = answer.body.result.fit.motor_limits;
    assert.deepEqual(check.exceeded.map((e) => e.limit), ["peak_torque_nm"], JSON.stringify(check));
    await page.locator("#motor-limits").waitFor();
    const peak = page.locator('#motor-limits li[data-limit="peak_torque_nm"]');
    assert.equal(await peak.getAttribute("data-status"), "exceeded");
    assertShowsNumber(await peak.textContent(), check.exceeded[0].needed, /against [^0-9]*(\d+\.\d+) N m/, "the torque the fit needs");
    assert.equal(await page.locator('#motor-limits li[data-limit="top_speed_rpm"]').getAttribute("data-status"), "within");
    await page.locator("#motor-limits [role=alert]").waitFor();
  }));
