// Drives `forage serve`: click a puck into the running mission and watch it
// delivered; drag an obstacle; fail a robot; save the session as a scenario.
// usage: node live.js URL SCREENSHOT_DIR
"use strict";
const path = require("path");
const fs = require("fs");
const { launch, deadline, check, waitFor } = require("./common");

(async () => {
  deadline(90);
  const [url, shots] = process.argv.slice(2);
  if (!/^http:\/\/127\.0\.0\.1:\d+\/\?token=[0-9a-f]{32}$/.test(url)) throw new Error("only 127.0.0.1, with the printed token, is allowed: " + url);
  fs.mkdirSync(shots, { recursive: true });
  const { ctx, close } = await launch();
  const errors = [];
  try {
    const page = ctx.pages()[0] || (await ctx.newPage());
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(url);
    await waitFor(page, () => window.forage && window.forage.state().frames > 2, null, 15000, "live frames");
    const st0 = await page.evaluate(() => window.forage.state());
    check(st0.mode === "live", "the page is in live mode");
    check(st0.robotsDrawn === 6, "six robots drawn");
    await waitFor(page, () => window.forage.state().time > 2, null, 15000, "the mission to run");

    // Add a green puck in the middle of the arena.
    const total0 = Number(await page.textContent("#total"));
    await page.check('input[name="tool"][value="puck"]');
    await page.selectOption("#puck-kind", "1");
    const [px, py] = await page.evaluate(() => window.forage.toScreen(15.5, 15.0));
    await page.mouse.click(px, py);
    await waitFor(page, (n) => Number(document.getElementById("total").textContent) === n + 1, total0, 10000, "the total to rise by one");
    check(true, "the mission's total rose from " + total0 + " to " + (total0 + 1));
    const added = total0;
    const p = await page.evaluate((i) => window.forage.pucks()[i], added);
    check(p.kind === 1 && Math.abs(p.x - 15.5) < 0.02 && Math.abs(p.y - 15.0) < 0.02, "the new puck is green, where it was clicked");
    await page.screenshot({ path: path.join(shots, "live-added.png") });

    // Drag an obstacle in an empty corner region.
    const obs0 = (await page.evaluate(() => window.forage.state())).obstacles;
    await page.check('input[name="tool"][value="obstacle"]');
    const [ax, ay] = await page.evaluate(() => window.forage.toScreen(9.0, 21.0));
    const [bx, by] = await page.evaluate(() => window.forage.toScreen(11.0, 19.5));
    await page.mouse.move(ax, ay);
    await page.mouse.down();
    await page.mouse.move((ax + bx) / 2, (ay + by) / 2);
    await page.mouse.move(bx, by);
    await page.mouse.up();
    await waitFor(page, (n) => window.forage.state().obstacles === n + 1, obs0, 10000, "the dragged obstacle");
    check(true, "dragging adds an obstacle");

    // Fail robot 5 by clicking it.
    await page.check('input[name="tool"][value="fail"]');
    const [rx, ry] = await page.evaluate(() => { const r = window.forage.robots()[5]; return window.forage.toScreen(r.x, r.y); });
    await page.mouse.click(rx, ry);
    await waitFor(page, () => window.forage.state().alive === 5, null, 10000, "robot 5 to fail");
    check(true, "clicking a robot in fail mode fails it");
    await page.check('input[name="tool"][value="select"]');

    // Speed up and wait for the clicked-in puck to be delivered.
    await page.selectOption("#speed", "200");
    await waitFor(page, (i) => { const q = window.forage.pucks()[i]; return q && q.state === "delivered"; }, added, 60000, "the added puck to be delivered");
    check(true, "the added puck was delivered");
    await page.screenshot({ path: path.join(shots, "live-delivered.png") });

    // The session saved as a scenario holds the three changes as timed events.
    // The save link carries the token; without it the server refuses.
    const bare = await page.evaluate(async () => (await fetch("scenario.toml")).status);
    check(bare === 403, "scenario.toml without the token is refused");
    const toml = await page.evaluate(async () => (await fetch(document.getElementById("save").href)).text());
    check(/add_pucks = \{ kind = "green"/.test(toml), "the saved scenario adds the green puck");
    check(/add_obstacle = \{ rect =/.test(toml), "the saved scenario adds the obstacle");
    check(/fail_robot = 5/.test(toml), "the saved scenario fails robot 5");
    fs.writeFileSync(path.join(shots, "live-session.toml"), toml);

    // Restart with a new seed at normal speed, then pause and step (on a
    // fresh mission, so it cannot have ended before the step).
    await page.selectOption("#speed", "1");
    // A seed a scenario file cannot hold is refused with the reason.
    await page.fill("#seed", "18446744073709551615");
    await page.click("#restart");
    await waitFor(page, () => /too large/.test(window.forage.state().message), null, 10000, "the seed refused");
    check(true, "a seed beyond 2^63 - 1 is refused: " + (await page.evaluate(() => window.forage.state().message)));
    await page.fill("#seed", "7");
    await page.click("#restart");
    await waitFor(page, () => window.forage.header() && window.forage.header().seed === 7 && window.forage.state().total === 54, null, 10000, "restart with seed 7");
    check(true, "restart with a new seed");
    if (!(await page.evaluate(() => window.forage.state().paused))) {
      await page.click("#play");
    }
    await waitFor(page, () => window.forage.state().paused, null, 5000, "pause");
    const f1 = (await page.evaluate(() => window.forage.state())).frames;
    await page.click("#fwd");
    await waitFor(page, (n) => window.forage.state().frames === n + 1, f1, 5000, "one step");
    check(true, "pause and step work");
    check(errors.length === 0, "no page errors" + (errors.length ? ": " + errors.join("; ") : ""));
    console.log("PASS");
  } finally {
    await close();
  }
})().catch((e) => { console.error("FAIL: " + e.message); process.exit(1); });
