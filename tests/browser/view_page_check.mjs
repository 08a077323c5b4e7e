// Opens an annloc replay page (view.html) in headless Chromium and checks it
// through the DevTools protocol, spoken over --remote-debugging-pipe (fd 3:
// commands in, fd 4: replies and events out, NUL-separated JSON); Node's
// built-ins only.
//
//   node view_page_check.mjs CHROMIUM PAGE.html SCREENSHOT.png
//
// Checks: no console error or uncaught exception; the slider moved by script
// moves the drawn robot; unticking a layer hides it (its pixels vanish from
// the canvas); a screenshot is not blank and shows the map (white free
// space, dark walls, the green truth trail: a tolerant histogram check).
// Prints one "PASS"/"FAIL" line per check, exits 1 on any failure.
import { spawn } from "node:child_process";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [chromiumBin, pagePath, shotPath] = process.argv.slice(2);
if (!chromiumBin || !pagePath || !shotPath) {
  console.error("usage: node view_page_check.mjs CHROMIUM PAGE.html SCREENSHOT.png");
  process.exit(2);
}

const profile = mkdtempSync(join(tmpdir(), "annloc-view-chromium-"));
const chrome = spawn(chromiumBin, [
  "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--no-default-browser-check",
  "--disable-extensions", "--disable-background-networking", "--disable-component-update",
  "--disable-sync", "--mute-audio", "--hide-scrollbars", "--window-size=1280,860",
  "--force-device-scale-factor=1", `--user-data-dir=${profile}`, "--remote-debugging-pipe",
  "about:blank",
], { stdio: ["ignore", "ignore", "pipe", "pipe", "pipe"] });
let chromeErr = "";
chrome.stderr.on("data", (d) => { chromeErr += d; });

const toChrome = chrome.stdio[3], fromChrome = chrome.stdio[4];
let nextId = 1;
const pending = new Map();
const listeners = [];
let buffer = Buffer.alloc(0);
fromChrome.on("data", (chunk) => {
  buffer = Buffer.concat([buffer, chunk]);
  let end;
  while ((end = buffer.indexOf(0)) >= 0) {
    const msg = JSON.parse(buffer.subarray(0, end).toString("utf8"));
    buffer = buffer.subarray(end + 1);
    if (msg.id && pending.has(msg.id)) {
      const { ok, fail } = pending.get(msg.id);
      pending.delete(msg.id);
      if (msg.error) fail(new Error(JSON.stringify(msg.error))); else ok(msg.result);
    } else if (msg.method) {
      for (const l of listeners) l(msg);
    }
  }
});
function send(method, params = {}, sessionId) {
  const id = nextId++;
  const msg = { id, method, params };
  if (sessionId) msg.sessionId = sessionId;
  toChrome.write(JSON.stringify(msg) + "\0");
  return new Promise((ok, fail) => pending.set(id, { ok, fail }));
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

let failures = 0;
function check(ok, what, detail = "") {
  console.log(`${ok ? "PASS" : "FAIL"}: ${what}${detail ? " (" + detail + ")" : ""}`);
  if (!ok) failures++;
}

async function main() {
  const watchdog = setTimeout(() => {
    console.log("FAIL: timed out after 45 s");
    chrome.kill("SIGKILL");
    process.exit(1);
  }, 45000);

  const { targetInfos } = await send("Target.getTargets");
  const pageTarget = targetInfos.find((t) => t.type === "page");
  const { sessionId: s } = await send("Target.attachToTarget",
                                      { targetId: pageTarget.targetId, flatten: true });
  const errors = [];
  listeners.push((m) => {
    if (m.sessionId !== s) return;
    if (m.method === "Runtime.consoleAPICalled" && (m.params.type === "error" || m.params.type === "assert")) {
      errors.push("console." + m.params.type + ": " + m.params.args.map((a) => a.value ?? a.description).join(" "));
    } else if (m.method === "Runtime.exceptionThrown") {
      const d = m.params.exceptionDetails;
      errors.push("exception: " + (d.exception?.description ?? d.text));
    } else if (m.method === "Log.entryAdded" && m.params.entry.level === "error") {
      errors.push("log: " + m.params.entry.text + " " + (m.params.entry.url ?? ""));
    }
  });
  const requests = [];
  listeners.push((m) => {
    if (m.sessionId === s && m.method === "Network.requestWillBeSent") requests.push(m.params.request.url);
  });
  await send("Runtime.enable", {}, s);
  await send("Log.enable", {}, s);
  await send("Page.enable", {}, s);
  await send("Network.enable", {}, s);
  await send("Emulation.setDeviceMetricsOverride",
             { width: 1280, height: 860, deviceScaleFactor: 1, mobile: false }, s);
  const loaded = new Promise((r) => listeners.push((m) => {
    if (m.sessionId === s && m.method === "Page.loadEventFired") r();
  }));
  const t0 = Date.now();
  await send("Page.navigate", { url: pathToFileURL(resolve(pagePath)).href }, s);
  await loaded;

  const evaluate = async (expr) => {
    const r = await send("Runtime.evaluate", { expression: expr, awaitPromise: true, returnByValue: true }, s);
    if (r.exceptionDetails) throw new Error(expr + ": " + (r.exceptionDetails.exception?.description ?? r.exceptionDetails.text));
    return r.result.value;
  };
  for (let k = 0; k < 200 && !(await evaluate("!!(window.annlocView && annlocView.imageReady)")); k++) await sleep(50);
  const loadMs = Date.now() - t0;
  check(await evaluate("!!(window.annlocView && annlocView.imageReady)"), "page ready with its map", `load ${loadMs} ms, in page ${Math.round(await evaluate("annlocView.loadMs"))} ms`);

  // Pixels of the map canvas close to an RGB colour (within 'tol' per channel).
  const countColor = (rgb, tol) => evaluate(`(() => {
      const c = document.getElementById("map"), g = c.getContext("2d");
      const d = g.getImageData(0, 0, c.width, c.height).data; let n = 0;
      for (let i = 0; i < d.length; i += 4)
        if (Math.abs(d[i] - ${rgb[0]}) <= ${tol} && Math.abs(d[i + 1] - ${rgb[1]}) <= ${tol} &&
            Math.abs(d[i + 2] - ${rgb[2]}) <= ${tol}) n++;
      return n; })()`);

  // The slider moves the drawn robot.
  const frames = await evaluate("Number(document.getElementById('slider').max) + 1");
  check(frames >= 3, "the page has frames", `${frames}`);
  const r0 = await evaluate("annlocView.robot");
  await evaluate(`(() => { const s = document.getElementById("slider");
      s.value = String(Math.floor(Number(s.max) * 0.6));
      s.dispatchEvent(new Event("input", { bubbles: true })); })()`);
  const r1 = await evaluate("annlocView.robot");
  const f1 = await evaluate("annlocView.frame");
  const moved = r0 && r1 ? Math.hypot(r1.x - r0.x, r1.y - r0.y) : 0;
  check(r0 && r1 && f1 > 0 && moved > 3, "moving the slider moves the robot",
        `frame ${f1}, robot moved ${moved.toFixed(1)} px`);

  // Toggling layers hides them: the beams' orange and the particles' count.
  const amber = [255, 179, 0];  // the beams colour (doors are orange)
  const beamsOn = await countColor(amber, 20);
  const particlesOn = await evaluate("annlocView.drawn.particles");
  await evaluate("document.getElementById('layer-beams').click()");
  const beamsOff = await countColor(amber, 20);
  check(beamsOn > 30 && beamsOff < beamsOn / 20, "unticking 'laser beams' hides them",
        `orange pixels ${beamsOn} -> ${beamsOff}`);
  await evaluate("document.getElementById('layer-beams').click()");
  check((await countColor(amber, 20)) > beamsOn / 2, "ticking it again shows them");
  await evaluate("document.getElementById('layer-particles').click()");
  const particlesOff = await evaluate("annlocView.drawn.particles");
  check(particlesOn > 0 && particlesOff === 0, "unticking 'particles' hides them",
        `particles drawn ${particlesOn} -> ${particlesOff}`);
  await evaluate("document.getElementById('layer-particles').click()");

  // Clicking the error plot jumps the slider.
  const box = await evaluate(`(() => { const r = document.getElementById("errplot").getBoundingClientRect();
      return { x: r.left + r.width * 0.25, y: r.top + r.height / 2 }; })()`);
  for (const type of ["mousePressed", "mouseReleased"]) {
    await send("Input.dispatchMouseEvent", { type, x: box.x, y: box.y, button: "left", clickCount: 1 }, s);
  }
  const f2 = await evaluate("annlocView.frame");
  check(f2 !== f1 && f2 > 0 && f2 < frames - 1, "clicking the error plot jumps the slider",
        `frame ${f1} -> ${f2}`);

  // Screenshot: not blank, shows the map.
  const shot = await send("Page.captureScreenshot", { format: "png" }, s);
  writeFileSync(shotPath, Buffer.from(shot.data, "base64"));
  const stats = await evaluate(`new Promise((ok) => { const im = new Image(); im.onload = () => {
      const c = document.createElement("canvas"); c.width = im.width; c.height = im.height;
      const g = c.getContext("2d"); g.drawImage(im, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let white = 0, dark = 0, green = 0; const colours = new Set();
      for (let i = 0; i < d.length; i += 4) {
        const r = d[i], gg = d[i + 1], b = d[i + 2];
        if (r > 240 && gg > 240 && b > 240) white++;
        if (r < 60 && gg < 60 && b < 60) dark++;
        if (gg > 120 && r < 90 && b < 110) green++;
        colours.add((r >> 4) << 8 | (gg >> 4) << 4 | (b >> 4));
      }
      const n = d.length / 4;
      ok({ width: c.width, height: c.height, white: white / n, dark: dark / n, green: green / n,
           colours: colours.size }); };
    im.src = "data:image/png;base64,${shot.data}"; })`);
  check(stats.width >= 800 && stats.colours >= 30, "the screenshot is not blank",
        `${stats.width}x${stats.height}, ${stats.colours} colour bins`);
  check(stats.white > 0.03 && stats.dark > 0.001 && stats.green > 0.0003,
        "the screenshot shows the map and the truth",
        `white ${(100 * stats.white).toFixed(1)}%, dark ${(100 * stats.dark).toFixed(2)}%, green ${(100 * stats.green).toFixed(2)}%`);

  // Self-contained: nothing but the page itself and data: URIs requested.
  const remote = requests.filter((u) => !u.startsWith("file:") && !u.startsWith("data:"));
  check(remote.length === 0, "no network request", remote.slice(0, 3).join(" "));
  check(errors.length === 0, "no console error", errors.slice(0, 5).join(" | "));

  clearTimeout(watchdog);
  await send("Browser.close").catch(() => {});
}

main().catch((e) => { console.log("FAIL: " + e.message); failures++; }).finally(() => {
  setTimeout(() => {
    if (chrome.exitCode === null) chrome.kill("SIGKILL");
    try { rmSync(profile, { recursive: true, force: true }); } catch { /* best effort */ }
    if (failures && chromeErr) console.log(chromeErr.split("\n").slice(-5).join("\n"));
    process.exit(failures ? 1 : 0);
  }, 300);
});
