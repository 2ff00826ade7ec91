// Shared by the browser tests: launch Debian's Chromium through playwright-core.
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const { chromium } = require("playwright-core");

const FLAGS = [
  "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
];

async function launch() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "forage-chromium-"));
  const ctx = await chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: FLAGS,
    viewport: { width: 1280, height: 800 },
  });
  const close = async () => {
    await ctx.close().catch(() => {});
    fs.rmSync(dir, { recursive: true, force: true });
  };
  return { ctx, close };
}

// Fails the script after `seconds`, so a test never hangs.
function deadline(seconds) {
  setTimeout(() => { console.error("FAIL: timed out after " + seconds + " s"); process.exit(3); }, seconds * 1000).unref();
}

function check(cond, msg) {
  if (!cond) throw new Error(msg);
  console.log("ok - " + msg);
}

async function waitFor(page, fn, arg, timeoutMs, what) {
  try {
    await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 100 });
  } catch (e) {
    const st = await page.evaluate(() => window.forage && window.forage.state()).catch(() => null);
    throw new Error("waiting for " + what + ": " + e.message.split("\n")[0] + "; page state " + JSON.stringify(st));
  }
}

module.exports = { launch, deadline, check, waitFor };
