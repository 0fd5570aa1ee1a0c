// Browser tests: serve dist/ on loopback, drive Debian's headless Chromium with
// playwright-core, and check what a user sees. Prints "N passed, M failed" last.
// Usage: node run.mjs [dist-dir]   (PERF=1 also measures frame times and timings)
import { chromium } from "playwright-core";
import { PNG } from "pngjs";
import http from "node:http";
import fs from "node:fs";
import path from "node:path";

const dist = path.resolve(process.argv[2] || path.join(import.meta.dirname, "../../dist"));
const out = path.resolve(process.env.BROWSER_OUT || path.join(import.meta.dirname, "out"));
fs.mkdirSync(out, { recursive: true });
const exe = process.env.CHROMIUM || "/usr/bin/chromium";
const fixtures = new Map([["/fixtures/corrupt.zip", Buffer.from("PK\x03\x04 this zip is damaged \x00\x01\x02")]]);
// Written by scripts/blender-test.sh when Blender could run here.
const blenderZip = path.join(import.meta.dirname, "out", "blender-session.zip");
if (fs.existsSync(blenderZip)) fixtures.set("/fixtures/blender.zip", fs.readFileSync(blenderZip));
const sharedData = path.resolve(process.env.SHARED_DATA || path.join(import.meta.dirname, "../../../shared/data"));
const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".json": "application/json",
  ".png": "image/png", ".zip": "application/zip", ".webmanifest": "application/manifest+json" };

const server = http.createServer((req, res) => {
  const url = new URL(req.url, "http://x");
  if (fixtures.has(url.pathname)) { res.writeHead(200, { "content-type": "application/zip" }); return res.end(fixtures.get(url.pathname)); }
  // Extra sessions for the measurements: ../shared/data and files named in PERF_FILES.
  let root = dist, rel = decodeURIComponent(url.pathname);
  if (rel.startsWith("/shared-data/")) { root = sharedData; rel = rel.slice("/shared-data".length); }
  if (rel.startsWith("/sub/path/")) { rel = rel.slice("/sub/path".length); }
  if (rel.startsWith("/perf/") && process.env.PERF_DIR) { root = path.resolve(process.env.PERF_DIR); rel = rel.slice("/perf".length); }
  let p = path.join(root, rel);
  if (!p.startsWith(root)) { res.writeHead(403); return res.end(); }
  if (fs.existsSync(p) && fs.statSync(p).isDirectory()) p = path.join(p, "index.html");
  if (!fs.existsSync(p)) { res.writeHead(404); return res.end("not found"); }
  res.writeHead(200, { "content-type": types[path.extname(p)] || "application/octet-stream", "cache-control": "no-store" });
  fs.createReadStream(p).pipe(res);
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const origin = `http://127.0.0.1:${server.address().port}`;

const common = ["--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"];
const WEBGPU = [...common, "--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader",
  "--use-angle=swiftshader", "--enable-unsafe-swiftshader"];
const WEBGL = [...common, "--use-angle=swiftshader", "--enable-unsafe-swiftshader"];

let passed = 0, failed = 0;
const results = [];
async function test(name, fn) {
  const t0 = Date.now();
  try { await fn(); passed++; results.push(`ok   ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`); console.log(`ok   ${name}`); }
  catch (e) { failed++; results.push(`FAIL ${name}: ${e.message}`); console.log(`FAIL ${name}: ${e.stack || e}`); }
}
function assert(c, m) { if (!c) throw new Error(m); }

async function open(args, query = "") {
  const browser = await chromium.launch({ executablePath: exe, args, headless: true });
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
  const logs = [], requests = [];
  page.on("console", (m) => logs.push(`${m.type()}: ${m.text()}`));
  page.on("pageerror", (e) => logs.push(`pageerror: ${e.message}`));
  page.on("request", (r) => requests.push(r.url()));
  await page.goto(`${origin}/${query}`);
  return { browser, page, logs, requests };
}

async function waitState(page, states, ms = 180000) {
  const t0 = Date.now();
  for (;;) {
    const s = await page.evaluate(() => window.threedflow ? window.threedflow.status() : null);
    if (s && states.includes(s.state)) return s;
    if (s && s.state === "error" && !states.includes("error")) throw new Error(`page error: ${s.error}`);
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${states}: ${JSON.stringify(s)}`);
    await page.waitForTimeout(250);
  }
}

function stats(png, rect) {
  const img = PNG.sync.read(png);
  let n = 0, sum = 0, sum2 = 0; const colors = new Set();
  for (let y = Math.floor(rect.y); y < rect.y + rect.height; y += 2) {
    for (let x = Math.floor(rect.x); x < rect.x + rect.width; x += 2) {
      const i = (y * img.width + x) * 4;
      const l = 0.299 * img.data[i] + 0.587 * img.data[i + 1] + 0.114 * img.data[i + 2];
      n++; sum += l; sum2 += l * l; colors.add((img.data[i] >> 3) << 10 | (img.data[i + 1] >> 3) << 5 | (img.data[i + 2] >> 3));
    }
  }
  const mean = sum / n;
  return { mean, std: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), colors: colors.size, img };
}

function diffFraction(a, b, rect) {
  let d = 0, n = 0;
  for (let y = Math.floor(rect.y); y < rect.y + rect.height; y += 2)
    for (let x = Math.floor(rect.x); x < rect.x + rect.width; x += 2) {
      const i = (y * a.width + x) * 4; n++;
      if (Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]) > 30) d++;
    }
  return d / n;
}

// The 3D view: left of the settings panel, above the timeline.
const VIEW = { x: 40, y: 60, width: 860, height: 480 };

await test("demo loads, summarizes and renders (WebGPU flags)", async () => {
  const { browser, page, logs, requests } = await open(WEBGPU);
  try {
    const s = await waitState(page, ["ready"]);
    assert(s.snapshots === 25 && s.levels === 25, `demo has 25 snapshots and levels: ${JSON.stringify(s)}`);
    await page.waitForTimeout(800);
    const shot = await page.screenshot({ path: path.join(out, "demo.png") });
    const st = stats(shot, VIEW);
    assert(st.std > 8 && st.colors > 20, `the 3D view looks blank: ${JSON.stringify({ mean: st.mean, std: st.std, colors: st.colors })}`);
    console.log(`     renderer ${s.renderer}; view std ${st.std.toFixed(1)}, ${st.colors} colours; ${s.faces} faces`);
    const foreign = requests.filter((u) => !u.startsWith(origin) && !u.startsWith("data:") && !u.startsWith("blob:"));
    assert(foreign.length === 0, `requests left the origin: ${foreign.join(", ")}`);
    const errors = logs.filter((l) => l.startsWith("pageerror") || l.includes("panicked"));
    assert(errors.length === 0, `errors in the console: ${errors.join(" | ")}`);

    // Clicking a timeline step changes what is drawn.
    const layout = await page.evaluate(() => window.threedflow.layout());
    const row = layout.rows.find((r) => r.level === 3) || layout.rows[2];
    assert(row, `no timeline rows: ${JSON.stringify(layout)}`);
    await page.mouse.click(row.x + row.width * 0.5, row.y + row.height / 2);
    await page.waitForTimeout(1000);
    const s2 = await page.evaluate(() => window.threedflow.status());
    assert(s2.level === row.level, `clicking row of level ${row.level} selected level ${s2.level} step ${s2.step}`);
    const shot2 = await page.screenshot({ path: path.join(out, "after-click.png") });
    const frac = diffFraction(st.img, PNG.sync.read(shot2), VIEW);
    assert(frac > 0.01, `the view did not change after clicking a step (${(frac * 100).toFixed(2)}% pixels)`);
    console.log(`     clicking level ${row.level} step 1 changed ${(frac * 100).toFixed(1)}% of the view`);

    // The settings offer the Blender recorder add-on, made in the page.
    const addon = (await page.evaluate(() => window.threedflow.layout())).addonButton;
    assert(addon, "no add-on button in the layout");
    const [dl] = await Promise.all([page.waitForEvent("download", { timeout: 10000 }),
      page.mouse.click(addon.x + addon.width / 2, addon.y + addon.height / 2)]);
    const zipPath = path.join(out, dl.suggestedFilename());
    await dl.saveAs(zipPath);
    const zipBytes = fs.readFileSync(zipPath);
    assert(dl.suggestedFilename() === "threedflow_recorder.zip" && zipBytes.subarray(0, 2).toString() === "PK"
      && zipBytes.includes(Buffer.from("threedflow_recorder/__init__.py")), `add-on download: ${dl.suggestedFilename()}, ${zipBytes.length} bytes`);
    console.log(`     the add-on button downloads ${dl.suggestedFilename()} (${zipBytes.length} bytes)`);

    // The whole session in one step shows every recorded brush stroke.
    await page.evaluate(() => window.threedflow.select(1, 0));
    await page.waitForTimeout(800);
    const s1 = await page.evaluate(() => window.threedflow.status());
    assert(s1.level === 1 && s1.strokeSegments > 100, `strokes drawn at level 1: ${s1.strokeSegments}`);
    await page.screenshot({ path: path.join(out, "strokes.png") });
    await page.evaluate(([l, st]) => window.threedflow.select(l, st), [s2.level, s2.step]);
    await page.waitForTimeout(500);

    // Arrow keys step.
    await page.keyboard.press("ArrowRight");
    await page.waitForTimeout(300);
    const s3 = await page.evaluate(() => window.threedflow.status());
    assert(s3.step === Math.min(s2.step + 1, s2.level - 1), `ArrowRight moved from step ${s2.step} to ${s3.step}`);
  } finally { await browser.close(); }
});

await test("a corrupt zip leads to 'error' with its message shown", async () => {
  const { browser, page } = await open(WEBGPU);
  try {
    await waitState(page, ["ready"]);
    const events = page.evaluate(() => new Promise((r) => {
      const seen = [];
      window.addEventListener("threedflow-status", (e) => { seen.push(e.detail.state); if (e.detail.state === "error") r(seen); });
    }));
    await page.evaluate((u) => window.threedflow.load(u), `${origin}/fixtures/corrupt.zip`);
    const s = await waitState(page, ["error"], 30000);
    assert(/corrupt\.zip/.test(s.error) && /zip/.test(s.error), `error names the file: ${s.error}`);
    const seen = await events;
    assert(seen.includes("loading") && seen.at(-1) === "error", `status events: ${seen}`);
    const text = await page.textContent("#status-line");
    assert(text.includes("corrupt.zip"), `the message is on the page: ${text}`);
    await page.screenshot({ path: path.join(out, "corrupt.png") });
  } finally { await browser.close(); }
});

await test("dropping a zip, then several snapshot files, opens them", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitState(page, ["ready"]);
    const drop = (files) => page.evaluate(async (files) => {
      const dt = new DataTransfer();
      for (const f of files) {
        const body = f.url ? await (await fetch(f.url)).arrayBuffer() : f.text;
        dt.items.add(new File([body], f.name));
      }
      const canvas = document.getElementById("threedflow_canvas");
      for (const type of ["dragenter", "dragover", "drop"]) {
        canvas.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
      }
    }, files);
    // Two loose OBJ snapshots.
    const quad = (z) => `v 0 0 0\nv 1 0 0\nv 1 1 ${z}\nv 0 1 0\nf 1 2 3 4\n`;
    await drop([{ name: "b/10.obj", text: quad(0.5) }, { name: "b/9.obj", text: quad(0) }]);
    let s = await waitState(page, ["ready"], 30000);
    for (let k = 0; k < 40 && s.snapshots !== 2; k++) { await page.waitForTimeout(250); s = await waitState(page, ["ready"], 30000); }
    assert(s.snapshots === 2 && s.levels === 2, `two dropped files make a 2-snapshot session: ${JSON.stringify(s)}`);
    // A zip.
    await drop([{ name: "dropped.zip", url: "static/demo.zip" }]);
    for (let k = 0; k < 80 && s.snapshots !== 25; k++) { await page.waitForTimeout(250); s = await page.evaluate(() => window.threedflow.status()); }
    s = await waitState(page, ["ready"], 60000);
    assert(s.snapshots === 25, `the dropped zip opened: ${JSON.stringify(s)}`);
  } finally { await browser.close(); }
});

await test("cancel stops a load and the page stays usable", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitState(page, ["ready"]);
    // Both requests reach the page before its next frame: the load starts, then is cancelled.
    await page.evaluate(() => { window.threedflow.load("static/demo.zip"); window.threedflow.cancel(); });
    await page.waitForTimeout(2500);
    let s = await page.evaluate(() => window.threedflow.status());
    assert(s.state === "ready" && s.phase === "cancelled" && s.snapshots === 25, `after cancel: ${JSON.stringify(s)}`);
    // The fresh worker summarizes again (it adopted the page's session).
    await page.evaluate(() => window.threedflow.load("static/demo.zip"));
    s = await waitState(page, ["loading", "summarizing", "ready"], 5000);
    await page.waitForTimeout(300);
    s = await waitState(page, ["ready"], 60000);
    assert(s.snapshots === 25 && s.phase !== "cancelled", `loads again after cancel: ${JSON.stringify(s)}`);
  } finally { await browser.close(); }
});

if (fixtures.has("/fixtures/blender.zip")) {
  await test("a session recorded in Blender opens in the page", async () => {
    const { browser, page } = await open(WEBGL, "?renderer=webgl&url=fixtures/blender.zip");
    try {
      const s = await waitState(page, ["ready"], 120000);
      assert(s.snapshots >= 7 && s.levels === s.snapshots, `recorded session: ${JSON.stringify(s)}`);
      await page.waitForTimeout(500);
      const st = stats(await page.screenshot({ path: path.join(out, "blender.png") }), VIEW);
      assert(st.std > 8, `the recorded mesh is drawn (std ${st.std.toFixed(1)})`);
      // The whole session in one step shows the strokes the recorder traced.
      await page.evaluate(() => window.threedflow.select(1, 0));
      await page.waitForTimeout(800);
      const s1 = await page.evaluate(() => window.threedflow.status());
      assert(s1.strokeSegments >= 12, `recorded strokes drawn at level 1: ${s1.strokeSegments}`);
      await page.screenshot({ path: path.join(out, "blender-strokes.png") });
    } finally { await browser.close(); }
  });
} else {
  console.log("skip a session recorded in Blender opens in the page (no recording: Blender did not run)");
}

await test("touch: one finger orbits, two fingers pinch to zoom", async () => {
  const browser = await chromium.launch({ executablePath: exe, args: WEBGL, headless: true });
  try {
    const page = await browser.newPage({ viewport: { width: 1200, height: 800 }, hasTouch: true, isMobile: false });
    await page.goto(`${origin}/?renderer=webgl`);
    await waitState(page, ["ready"]);
    await page.waitForTimeout(500);
    const cdp = await page.context().newCDPSession(page);
    const touch = (type, pts) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: pts.map(([x, y], id) => ({ x, y, id })) });
    const cam = async () => (await page.evaluate(() => window.threedflow.status())).camera;
    const c0 = await cam();
    // One finger: a horizontal drag across the view.
    await touch("touchStart", [[400, 300]]);
    for (let i = 1; i <= 10; i++) { await touch("touchMove", [[400 + 20 * i, 300]]); await page.waitForTimeout(30); }
    await touch("touchEnd", []);
    await page.waitForTimeout(300);
    const c1 = await cam();
    assert(Math.abs(c1.yaw - c0.yaw) > 0.5 && Math.abs(c1.distance - c0.distance) < 1e-3 * c0.distance,
      `a one-finger drag orbits: ${JSON.stringify({ c0, c1 })}`);
    // Two fingers moving apart: zoom in (the camera comes closer).
    await touch("touchStart", [[450, 300], [550, 300]]);
    for (let i = 1; i <= 10; i++) { await touch("touchMove", [[450 - 10 * i, 300], [550 + 10 * i, 300]]); await page.waitForTimeout(30); }
    await touch("touchEnd", []);
    await page.waitForTimeout(300);
    const c2 = await cam();
    assert(c2.distance < 0.8 * c1.distance, `spreading two fingers zooms in: ${JSON.stringify({ c1, c2 })}`);
    console.log(`     orbit ${(c1.yaw - c0.yaw).toFixed(2)} rad; pinch distance ${c1.distance.toFixed(2)} -> ${c2.distance.toFixed(2)}`);
  } finally { await browser.close(); }
});

await test("without WebGPU the WebGL2 path renders", async () => {
  const { browser, page } = await open(WEBGL);
  try {
    const s = await waitState(page, ["ready"]);
    assert(s.renderer === "webgl", `renderer is ${s.renderer}`);
    await page.waitForTimeout(800);
    const shot = await page.screenshot({ path: path.join(out, "webgl.png") });
    const st = stats(shot, VIEW);
    assert(st.std > 8 && st.colors > 20, `blank WebGL2 view: std ${st.std}`);
  } finally { await browser.close(); }
});

await test("embed mode shows the view and the timeline only", async () => {
  const { browser, page } = await open(WEBGL, "?embed=1&renderer=webgl");
  try {
    await waitState(page, ["ready"]);
    await page.waitForTimeout(500);
    const shot = await page.screenshot({ path: path.join(out, "embed.png") });
    const st = stats(shot, { x: 990, y: 30, width: 200, height: 300 });
    assert(st.std < 4, `embed: no settings panel on the right (std ${st.std.toFixed(1)})`);
    const view = stats(shot, VIEW);
    assert(view.std > 8, `embed: the mesh is drawn`);
  } finally { await browser.close(); }
});

await test("works under a sub-path, and offline after the first visit", async () => {
  const browser = await chromium.launch({ executablePath: exe, args: WEBGL, headless: true });
  try {
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 } });
    const page = await context.newPage();
    await page.goto(`${origin}/sub/path/?renderer=webgl`);
    await waitState(page, ["ready"]);
    await page.evaluate(() => navigator.serviceWorker.ready.then(() => new Promise((r) => setTimeout(r, 1500))));
    await context.setOffline(true);
    await page.reload();
    const s = await waitState(page, ["ready"], 60000);
    assert(s.snapshots === 25, `offline reload shows the demo: ${JSON.stringify(s)}`);
    await page.screenshot({ path: path.join(out, "offline.png") });
  } finally { await browser.close(); }
});

if (process.env.PERF) {
  await test("perf: frame times while summarizing and time to a new step", async () => {
    const { browser, page } = await open(WEBGPU, "");
    try {
      // Start from an idle page (the demo is shown), then open the session to measure.
      await waitState(page, ["ready"]);
      await page.waitForTimeout(1500);
      await page.evaluate(() => {
        window.__long = [];
        try { new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__long.push(e.duration); }).observe({ type: "longtask", buffered: false }); } catch (e) {}
      });
      const frames = await page.evaluate((url) => new Promise((resolve) => {
        window.threedflow.load(url);
        const times = []; let last = performance.now(); let sawWork = false;
        function tick(t) {
          const s = window.threedflow && window.threedflow.status();
          if (s && (s.state === "loading" || s.state === "summarizing")) { sawWork = true; times.push(t - last); }
          last = t;
          if (s && s.state === "ready" && sawWork) return resolve(times);
          if (s && s.state === "error") return resolve(times);
          requestAnimationFrame(tick);
        }
        requestAnimationFrame(tick);
      }).then((t) => t), process.env.PERF_URL);
      const s = await waitState(page, ["ready"]);
      frames.sort((a, b) => a - b);
      const med = frames[Math.floor(frames.length / 2)] || 0, p95 = frames[Math.floor(frames.length * 0.95)] || 0;
      const span = frames.reduce((a, b) => a + b, 0);
      console.log(`     frames while working: ${frames.length} in ${(span / 1000).toFixed(2)} s (${(frames.length / (span / 1000)).toFixed(1)} fps on average), median ${med.toFixed(1)} ms, p95 ${p95.toFixed(1)} ms`);
      const long = await page.evaluate(() => window.__long);
      console.log(`     main-thread long tasks (>50 ms) until ready: ${long.length}, ${long.reduce((a, b) => a + b, 0).toFixed(0)} ms in all, longest ${Math.max(0, ...long).toFixed(0)} ms`);
      console.log(`     worker: read ${s.workerReadSeconds?.toFixed(2)} s, summarize ${s.workerSummarizeSeconds?.toFixed(3)} s`);
      // Idle frame times, for comparison (the software renderer alone).
      const idle = await page.evaluate(() => new Promise((resolve) => {
        const times = []; let last = performance.now();
        function tick(t) { times.push(t - last); last = t; if (times.length < 60) requestAnimationFrame(tick); else resolve(times); }
        requestAnimationFrame(tick);
      }));
      idle.sort((a, b) => a - b);
      console.log(`     idle frames: median ${idle[30].toFixed(1)} ms`);
      const times = [];
      for (let k = 0; k < 6; k++) {
        const layout = await page.evaluate(() => window.threedflow.layout());
        const row = layout.rows[Math.min(k, layout.rows.length - 1)];
        const before = await page.evaluate(() => window.threedflow.status());
        await page.mouse.click(row.x + row.width * (0.15 + 0.13 * k), row.y + row.height / 2);
        await page.waitForTimeout(1200);
        const st = await page.evaluate(() => window.threedflow.status());
        if (st.level !== before.level || st.step !== before.step) times.push(`${st.selectToFrameMs?.toFixed(0)} (build ${st.meshBuildMs?.toFixed(0)}, ${st.faces} faces)`);
      }
      console.log(`     select → frame ms: ${times.join("; ")}`);
    } finally { await browser.close(); }
  });
}

server.close();
fs.writeFileSync(path.join(out, "results.txt"), results.join("\n") + "\n");
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
