// Opens a self-contained HTML replay from a file URL, plays it to the end and
// checks the page against the mission's report.
// usage: node replay.js PAGE.html EXPECTED.json SCREENSHOT_DIR
"use strict";
const path = require("path");
const fs = require("fs");
const { launch, deadline, check, waitFor } = require("./common");

(async () => {
  deadline(90);
  const [html, expectedFile, shots] = process.argv.slice(2);
  const expected = JSON.parse(fs.readFileSync(expectedFile, "utf8"));
  fs.mkdirSync(shots, { recursive: true });
  const { ctx, close } = await launch();
  const errors = [];
  try {
    const page = ctx.pages()[0] || (await ctx.newPage());
    page.on("pageerror", (e) => errors.push(String(e)));
    page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) errors.push("network request " + r.url()); });
    await page.goto("file://" + path.resolve(html));
    await waitFor(page, () => window.forage && window.forage.state().frames > 0, null, 10000, "the replay to load");
    let st = await page.evaluate(() => window.forage.state());
    check(st.frame === 0 && st.time === 0, "the page opens at t = 0");
    check(st.robotsDrawn === expected.robots, "robots drawn " + st.robotsDrawn + " = report's " + expected.robots);
    check(st.total === expected.pucks_at_start, "pucks " + st.total + " = " + expected.pucks_at_start);
    await page.screenshot({ path: path.join(shots, "replay-start.png") });

    await page.selectOption("#speed", "200");
    await page.click("#play");
    await waitFor(page, () => { const s = window.forage.state(); return s.frame === s.frames - 1; }, null, 60000, "the replay to play to the end");
    st = await page.evaluate(() => window.forage.state());
    const shown = Number(await page.textContent("#delivered"));
    check(shown === expected.delivered, "delivered counter " + shown + " = report's " + expected.delivered);
    check(Number(await page.textContent("#total")) === expected.pucks, "total counter = report's " + expected.pucks);
    check(Math.abs(st.time - expected.end_time) < 1e-6, "the last frame is at the end time " + expected.end_time);
    check(st.robotsDrawn === expected.robots, "robots drawn at the end " + st.robotsDrawn);
    const rowsDelivered = await page.$$eval("#robot-table tbody tr", (rows) => rows.map((r) => Number(r.children[3].textContent)));
    check(JSON.stringify(rowsDelivered) === JSON.stringify(expected.per_robot), "per-robot delivered " + JSON.stringify(rowsDelivered) + " = report's");
    await page.screenshot({ path: path.join(shots, "replay-end.png") });

    // Scrub back to a quarter of the way with the mouse.
    const box = await page.locator("#scrubber").boundingBox();
    await page.mouse.click(box.x + box.width * 0.25, box.y + box.height / 2);
    const back = await page.evaluate(() => window.forage.state());
    check(back.time < st.time * 0.5 && back.time > 0, "the scrubber moves time back (to " + back.time.toFixed(1) + " s)");
    const clock = await page.textContent("#time");
    check(Math.abs(Number(clock) - back.time) < 0.051, "the panel shows the scrubbed time");
    await page.click("#back");
    const stepped = await page.evaluate(() => window.forage.state());
    check(stepped.frame === back.frame - 1, "step back goes one frame back");
    await page.click("#fwd");
    await page.click("#fwd");
    check((await page.evaluate(() => window.forage.state())).frame === back.frame + 1, "step forward goes one frame on");

    // Body = speciality, ring = state, each in its own palette, with a legend.
    await page.setViewportSize({ width: 2000, height: 1600 });
    await page.evaluate(() => window.forage.seek(window.forage.state().frame));
    const look = await page.evaluate(() => {
      const f = window.forage, h = f.header(), S = f.style(), rad = h.robot_radius;
      return f.robots().filter((r) => r.alive).map((r) => {
        const back = f.pixel(r.x - Math.cos(r.heading) * rad * 0.45, r.y - Math.sin(r.heading) * rad * 0.45);
        const ring = [];
        for (let i = 0; i < 36; i++) { const a = i / 36 * 2 * Math.PI; ring.push(f.pixel(r.x + Math.cos(a) * rad * 0.86, r.y + Math.sin(a) * rad * 0.86)); }
        const body = r.speciality >= 0 ? h.kinds[r.speciality].colour : S.robotAny;
        return { behaviour: r.behaviour, body, back, ring, want: S.behaviours[r.behaviour] };
      });
    });
    check(look.length === expected.robots, "every robot looked at (" + look.length + ")");
    const rgb = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
    const near = (p, hex, tol) => rgb(hex).every((c, i) => Math.abs(c - p[i]) <= tol);
    for (const l of look) {
      check(near(l.back, l.body, 24), "a robot's body is its speciality's colour " + l.body + ", got " + l.back);
      const hits = l.ring.filter((p) => near(p, l.want[0], 48)).length;
      if (l.want[1]) check(hits >= 4 && hits <= 30, l.behaviour + ": a dashed ring of " + l.want[0] + " (" + hits + " of 36 samples)");
      else check(hits >= 28, l.behaviour + ": a solid ring of " + l.want[0] + " (" + hits + " of 36 samples)");
      check(!near(l.back, l.want[0], 24), "the body and the ring differ in colour");
    }
    const legend = await page.evaluate(() => ({
      bodies: [...document.querySelectorAll("#legend .bodies .li")].map((e) => e.textContent),
      rings: [...document.querySelectorAll("#legend .rings .li")].map((e) => e.textContent),
      titles: [...document.querySelectorAll("#legend .lt")].map((e) => e.textContent),
    }));
    check(JSON.stringify(legend.titles) === JSON.stringify(["body = speciality", "ring = state"]), "the legend has a body and a ring group: " + legend.titles);
    check(JSON.stringify(legend.bodies) === JSON.stringify(["any kind"]), "a homogeneous team's bodies: " + legend.bodies);
    for (const b of ["WanderForObject", "MoveToObject", "MoveToHome"]) check(legend.rings.includes(b), "the legend lists " + b + ": " + legend.rings);
    // Every state of the machine has its entry (a robot in any state can be
    // looked up), each once, in the machine's order.
    const states = await page.evaluate(() => [...new Set(window.forage.header().states)]);
    check(JSON.stringify(legend.rings) === JSON.stringify(states), "the legend lists every state: " + legend.rings + " vs " + states);
    check((await page.textContent("#robots")) === String(expected.robots), "with none failed, the robots card is the team's size");
    await page.screenshot({ path: path.join(shots, "replay-palettes.png") });
    await page.setViewportSize({ width: 1280, height: 800 });
    await page.evaluate(() => window.forage.seek(window.forage.state().frame));

    // Select a robot by clicking it on the canvas: it and its target are highlighted.
    const [rx, ry] = await page.evaluate(() => { const r = window.forage.robots()[1]; return window.forage.toScreen(r.x, r.y); });
    await page.mouse.click(rx, ry);
    check((await page.evaluate(() => window.forage.state())).selected === 1, "clicking a robot selects it");
    await page.screenshot({ path: path.join(shots, "replay-selected.png") });
    const rows = await page.$$eval("#robot-table tbody tr", (r) => r.length);
    check(rows === expected.robots, "the table lists every robot");
    await page.click("#robot-table tbody tr:nth-child(1)");
    check((await page.evaluate(() => window.forage.state())).selected === 0, "clicking a row selects its robot");
    check(errors.length === 0, "no page errors and no network requests" + (errors.length ? ": " + errors.join("; ") : ""));
    console.log("PASS");
  } finally {
    await close();
  }
})().catch((e) => { console.error("FAIL: " + e.message); process.exit(1); });
