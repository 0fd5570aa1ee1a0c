// Browser tests: serve dist/ on loopback, drive Debian's headless Chromium with
// playwright-core, and check what a user sees. Prints "N passed, M failed" last.
// Usage: node run.mjs [dist-dir]   (PERF=1 also measures frame times and timings;
// ONLY=a,b runs the tests whose name contains a or b)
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
// A session bigger than the demo, for cancelling in every phase (scripts/browser-test.sh
// writes it with the CLI's synth).
const bigZip = path.join(out, "big.zip");
if (fs.existsSync(bigZip)) fixtures.set("/fixtures/big.zip", fs.readFileSync(bigZip));
const sharedData = path.resolve(process.env.SHARED_DATA || path.join(import.meta.dirname, "../../../shared/data"));
const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".json": "application/json",
  ".png": "image/png", ".zip": "application/zip", ".webmanifest": "application/manifest+json",
  ".3dflow": "application/octet-stream" };

const server = http.createServer((req, res) => {
  const url = new URL(req.url, "http://x");
  if (fixtures.has(url.pathname)) { res.writeHead(200, { "content-type": "application/zip" }); return res.end(fixtures.get(url.pathname)); }
  // /slow/NAME: a fixture sent 16 KiB every 50 ms (a download that lasts).
  if (url.pathname.startsWith("/slow/") && fixtures.has(`/fixtures/${url.pathname.slice(6)}`)) {
    const body = fixtures.get(`/fixtures/${url.pathname.slice(6)}`);
    res.writeHead(200, { "content-type": "application/zip", "content-length": body.length });
    let at = 0;
    const tick = setInterval(() => {
      if (res.destroyed || at >= body.length) { clearInterval(tick); return res.end(); }
      res.write(body.subarray(at, at + 16384)); at += 16384;
    }, 50);
    req.on("close", () => clearInterval(tick));
    return;
  }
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
  "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
  // CHROMIUM_FLAGS="…": more flags, for a bench (e.g. `--js-flags=--perf-basic-prof`,
  // which lets `perf` name the page's and the workers' JIT-compiled functions).
  ...(process.env.CHROMIUM_FLAGS || "").split(" ").filter(Boolean)];
const WEBGPU = [...common, "--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader",
  "--use-angle=swiftshader", "--enable-unsafe-swiftshader"];
const WEBGL = [...common, "--use-angle=swiftshader", "--enable-unsafe-swiftshader"];

let passed = 0, failed = 0;
const results = [];
async function test(name, fn) {
  if (process.env.ONLY && !process.env.ONLY.split(",").some((o) => name.includes(o))) return;
  const t0 = Date.now();
  try { await fn(); passed++; results.push(`ok   ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`); console.log(`ok   ${name}`); }
  catch (e) { failed++; results.push(`FAIL ${name}: ${e.message}`); console.log(`FAIL ${name}: ${e.stack || e}`); }
}
function assert(c, m) { if (!c) throw new Error(m); }

async function open(args, query = "", viewport = { width: 1200, height: 800 }, extra = {}) {
  const browser = await chromium.launch({ executablePath: exe, args, headless: true });
  const context = await browser.newContext({ viewport, ...extra });
  const page = await context.newPage();
  const logs = [], requests = [];
  page.on("console", (m) => { logs.push(`${m.type()}: ${m.text()}`); if (process.env.PERF_CONSOLE && m.text().includes(process.env.PERF_CONSOLE)) console.log(`[${(Date.now() % 100000) / 1000}] ${m.text()}`); });
  page.on("pageerror", (e) => logs.push(`pageerror: ${e.message}`));
  page.on("request", (r) => requests.push(r.url()));
  await page.goto(`${origin}/${query}`);
  return { browser, context, page, logs, requests };
}

// Every wait below waits for the outcome of its own action, never for a state that may
// already hold: status().job numbers the jobs (loads, opens, re-summaries) the page
// started, so "job > before && ready" can only be the end of a job started after
// `before`; meshVersion/drawnVersion say that a new mesh has been drawn.
const status = (page) => page.evaluate(() => window.threedflow ? window.threedflow.status() : null);
const layoutOf = (page) => page.evaluate(() => window.threedflow.layout());

async function waitFor(page, pred, what, ms = 180000) {
  const t0 = Date.now();
  for (;;) {
    const s = await status(page);
    if (s && pred(s)) return s;
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}: ${JSON.stringify(s)}`);
    await page.waitForTimeout(100);
  }
}

function failOnError(s, states) {
  if (s.state === "error" && !states.includes("error")) throw new Error(`page error: ${s.error}`);
}

// The end of the job a page load starts (the demo, or ?url=): "ready" or, if listed, "error".
async function waitFirstJob(page, states = ["ready"], ms = 180000) {
  return waitFor(page, (s) => s.job >= 1 && (failOnError(s, states), states.includes(s.state)),
    `the first job to end in ${states}`, ms);
}

// Runs `action`, then waits for the end of a job it started.
async function afterJob(page, action, states = ["ready"], ms = 180000) {
  const before = (await status(page)).job;
  await action();
  return waitFor(page, (s) => s.job > before && (failOnError(s, states), states.includes(s.state)),
    `a job after ${before} to end in ${states}`, ms);
}

// Runs `action`, then waits until a mesh built after it has been drawn.
async function afterDraw(page, action, ms = 60000) {
  const before = (await status(page)).meshVersion;
  await action();
  const s = await waitFor(page, (s) => s.meshVersion > before && s.drawnVersion === s.meshVersion,
    `a new mesh after version ${before} drawn`, ms);
  // One more animation frame, so that the compositor shows it.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  return s;
}

// The mesh of the latest job drawn (after waitFirstJob / afterJob).
async function drawn(page, ms = 60000) {
  const s = await waitFor(page, (s) => s.meshVersion > 0 && s.drawnVersion === s.meshVersion, "the mesh drawn", ms);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  return s;
}

const rectOf = (v) => ({ x: v.x, y: v.y, width: v.width, height: v.height });
const center = (r) => [r.x + r.width / 2, r.y + r.height / 2];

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

// Pixels whose colour differs between two screenshots of one size.
function pixelsDiffering(a, b) {
  let differ = 0;
  for (let k = 0; k < a.data.length; k += 4) {
    if (a.data[k] !== b.data[k] || a.data[k + 1] !== b.data[k + 1] || a.data[k + 2] !== b.data[k + 2]) differ++;
  }
  return differ;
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

// Bounding box of the pixels of `rect` that differ from the view's background (28, 30, 36),
// leaving out the band of overlay buttons at the top.
function modelBox(img, rect, top = 60) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let y = Math.floor(rect.y + top); y < rect.y + rect.height; y++)
    for (let x = Math.floor(rect.x); x < rect.x + rect.width; x++) {
      const i = (y * img.width + x) * 4;
      if (Math.abs(img.data[i] - 28) + Math.abs(img.data[i + 1] - 30) + Math.abs(img.data[i + 2] - 36) > 40) {
        x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
      }
    }
  return { w: x1 - x0, h: y1 - y0 };
}

// Pixels that are gold (the highlight and outline colours) in `rect`.
function goldPixels(img, rect) {
  let n = 0;
  for (let y = Math.floor(rect.y); y < rect.y + rect.height; y++)
    for (let x = Math.floor(rect.x); x < rect.x + rect.width; x++) {
      const i = (y * img.width + x) * 4;
      const [r, g, b] = [img.data[i], img.data[i + 1], img.data[i + 2]];
      if (r > 120 && r > b + 60 && g > b + 20) n++;
    }
  return n;
}

// Scrolls the settings panel, as a visitor does with the wheel, until the named control is
// in sight (the panel is taller than the page on small screens); returns its rectangle.
async function scrollToControl(page, name) {
  for (let i = 0; i < 20; i++) {
    const l = await layoutOf(page);
    const r = l[name], h = await page.evaluate(() => window.innerHeight);
    if (r && r.y >= 0 && r.y + r.height <= h) return r;
    await page.mouse.move(Math.round(page.viewportSize().width - 120), Math.round(h / 2));
    await page.mouse.wheel(0, r && r.y < 0 ? -200 : 200);
    await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res))));
  }
  throw new Error(`${name} never came into sight`);
}

async function dropFiles(page, files) {
  await page.evaluate(async (files) => {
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
}

async function download(page, click, ms = 20000) {
  const [dl] = await Promise.all([page.waitForEvent("download", { timeout: ms }), click()]);
  const p = path.join(out, `dl-${Date.now()}-${dl.suggestedFilename()}`);
  await dl.saveAs(p);
  return { name: dl.suggestedFilename(), bytes: fs.readFileSync(p) };
}

await test("demo loads, summarizes and renders (WebGPU flags)", async () => {
  const { browser, page, logs, requests } = await open(WEBGPU);
  try {
    const s = await waitFirstJob(page);
    assert(s.snapshots === 25 && s.levels === 25, `demo has 25 snapshots and levels: ${JSON.stringify(s)}`);
    await drawn(page);
    const view = rectOf((await layoutOf(page)).view);
    const shot = await page.screenshot({ path: path.join(out, "demo.png") });
    const st = stats(shot, view);
    assert(st.std > 8 && st.colors > 20, `the 3D view looks blank: ${JSON.stringify({ mean: st.mean, std: st.std, colors: st.colors })}`);
    console.log(`     renderer ${s.renderer}${s.software ? " (software)" : ""}; view std ${st.std.toFixed(1)}, ${st.colors} colours; ${s.faces} faces`);
    const foreign = requests.filter((u) => !u.startsWith(origin) && !u.startsWith("data:") && !u.startsWith("blob:"));
    assert(foreign.length === 0, `requests left the origin: ${foreign.join(", ")}`);
    const errors = logs.filter((l) => l.startsWith("pageerror") || l.includes("panicked"));
    assert(errors.length === 0, `errors in the console: ${errors.join(" | ")}`);
    // Read by two helper workers (each snapshot after a helper's first sent as its changes
    // from the one before, rebuilt by the reading worker), the session summarizes to the
    // very file the CLI writes for it (scripts/browser-test.sh makes it).
    const native = path.join(out, "demo-summary.json");
    if (fs.existsSync(native)) {
      assert(s.workerReaders === 2, `the demo read by two helpers: ${s.workerReaders}`);
      const exp = (await layoutOf(page)).exportButton;
      const dl = await download(page, () => page.mouse.click(...center(exp)));
      assert(dl.bytes.toString() === fs.readFileSync(native, "utf8"),
        `the page's summary.json of the demo is the CLI's (${dl.bytes.length} bytes against ${fs.statSync(native).size})`);
    } else console.log("     (no native summary of the demo to compare with: run scripts/browser-test.sh)");

    // Clicking a timeline step changes what is drawn.
    const layout = await layoutOf(page);
    const row = layout.rows.find((r) => r.level === 3) || layout.rows[2];
    assert(row, `no timeline rows: ${JSON.stringify(layout)}`);
    const s2 = await afterDraw(page, () => page.mouse.click(row.x + row.width * 0.5, row.y + row.height / 2));
    assert(s2.level === row.level, `clicking row of level ${row.level} selected level ${s2.level} step ${s2.step}`);
    const shot2 = await page.screenshot({ path: path.join(out, "after-click.png") });
    const frac = diffFraction(st.img, PNG.sync.read(shot2), view);
    assert(frac > 0.01, `the view did not change after clicking a step (${(frac * 100).toFixed(2)}% pixels)`);
    console.log(`     clicking level ${row.level} step ${s2.step + 1} changed ${(frac * 100).toFixed(1)}% of the view`);

    // The settings offer the Blender recorder add-on, made in the page.
    assert((await layoutOf(page)).addonButton, "no add-on button in the layout");
    const addon = await scrollToControl(page, "addonButton");
    const zip = await download(page, () => page.mouse.click(...center(addon)));
    assert(zip.name === "threedflow_recorder.zip" && zip.bytes.subarray(0, 2).toString() === "PK"
      && zip.bytes.includes(Buffer.from("threedflow_recorder/__init__.py")), `add-on download: ${zip.name}, ${zip.bytes.length} bytes`);
    console.log(`     the add-on button downloads ${zip.name} (${zip.bytes.length} bytes)`);

    // The whole session in one step shows every recorded brush stroke, and is shown as
    // a change of the first snapshot: Before is the initial mesh, not an empty scene.
    const s1 = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(1, 0)));
    assert(s1.level === 1 && s1.strokeSegments > 100, `strokes drawn at level 1: ${s1.strokeSegments}`);
    assert(s1.fromInitial && s1.stepAdded > 0, `level 1 is shown against the first snapshot: ${JSON.stringify(s1)}`);
    await page.screenshot({ path: path.join(out, "strokes.png") });
    const b1 = await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ before: true })));
    assert(b1.before && b1.faces > 0, `Before at level 1 draws the initial mesh: ${b1.faces} faces`);
    await page.screenshot({ path: path.join(out, "level1-before.png") });
    await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ before: false })));
    await afterDraw(page, () => page.evaluate(([l, st]) => window.threedflow.select(l, st), [s2.level, s2.step]));

    // Arrow keys step.
    await page.keyboard.press("ArrowRight");
    const s3 = await waitFor(page, (s) => s.step !== s2.step || s2.step === s2.level - 1, "ArrowRight to step", 20000);
    assert(s3.step === Math.min(s2.step + 1, s2.level - 1), `ArrowRight moved from step ${s2.step} to ${s3.step}`);
  } finally { await browser.close(); }
});

await test("a corrupt zip leads to 'error' with its message shown, then the demo opens again", async () => {
  const { browser, page } = await open(WEBGPU);
  try {
    await waitFirstJob(page);
    const events = page.evaluate(() => new Promise((r) => {
      const seen = [];
      window.addEventListener("threedflow-status", (e) => { seen.push(e.detail.state); if (e.detail.state === "error") r(seen); });
    }));
    const s = await afterJob(page, () => page.evaluate((u) => window.threedflow.load(u), `${origin}/fixtures/corrupt.zip`), ["error"], 30000);
    assert(/corrupt\.zip/.test(s.error) && /not a zip file, or an incomplete one/.test(s.error) && !/EOCD/.test(s.error),
      `error names the file in plain words: ${s.error}`);
    assert(s.snapshots === 25, `the demo stays on screen: ${s.snapshots}`);
    const seen = await events;
    assert(seen.includes("loading") && seen.at(-1) === "error", `status events: ${seen}`);
    const text = await page.textContent("#status-line");
    assert(text.includes("corrupt.zip"), `the message is on the page: ${text}`);
    await page.screenshot({ path: path.join(out, "corrupt.png") });
    const again = await afterJob(page, () => page.evaluate(() => window.threedflow.load("static/demo.zip")));
    assert(again.snapshots === 25 && again.error === null, `the demo opens after the error: ${JSON.stringify(again)}`);
  } finally { await browser.close(); }
});

// A zip made here: each entry stored, or (bomb) a deflated entry whose header says it
// inflates to `declared` bytes.
function crc32(buf) {
  let c, crc = 0xffffffff;
  for (let n = 0; n < buf.length; n++) {
    c = (crc ^ buf[n]) & 0xff;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    crc = (crc >>> 8) ^ c;
  }
  return (crc ^ 0xffffffff) >>> 0;
}
function zipOf(entries) {
  const locals = [], centrals = [];
  let offset = 0;
  for (const e of entries) {
    const name = Buffer.from(e.name), data = e.data, method = e.declared ? 8 : 0;
    const size = e.declared || data.length, crc = e.declared ? 0 : crc32(data);
    const lh = Buffer.alloc(30);
    lh.writeUInt32LE(0x04034b50, 0); lh.writeUInt16LE(20, 4); lh.writeUInt16LE(method, 8);
    lh.writeUInt32LE(crc, 14); lh.writeUInt32LE(data.length, 18); lh.writeUInt32LE(size, 22); lh.writeUInt16LE(name.length, 26);
    const ch = Buffer.alloc(46);
    ch.writeUInt32LE(0x02014b50, 0); ch.writeUInt16LE(20, 4); ch.writeUInt16LE(20, 6); ch.writeUInt16LE(method, 10);
    ch.writeUInt32LE(crc, 16); ch.writeUInt32LE(data.length, 20); ch.writeUInt32LE(size, 24); ch.writeUInt16LE(name.length, 28);
    ch.writeUInt32LE(offset, 42);
    locals.push(lh, name, data); centrals.push(ch, name);
    offset += 30 + name.length + data.length;
  }
  const cd = Buffer.concat(centrals);
  const end = Buffer.alloc(22);
  end.writeUInt32LE(0x06054b50, 0); end.writeUInt16LE(entries.length, 8); end.writeUInt16LE(entries.length, 10);
  end.writeUInt32LE(cd.length, 12); end.writeUInt32LE(offset, 16);
  return Buffer.concat([...locals, cd, end]);
}

// `zip`'s entries, as they are, written in the reverse order (each local header and its
// data moved; the central directory's offsets follow them).
function reversedZip(zip) {
  const end = zip.lastIndexOf(Buffer.from([0x50, 0x4b, 0x05, 0x06]));
  const count = zip.readUInt16LE(end + 10), cdAt = zip.readUInt32LE(end + 16);
  const entries = [];
  for (let i = 0, at = cdAt; i < count; i++) {
    const nameLen = zip.readUInt16LE(at + 28), extraLen = zip.readUInt16LE(at + 30), commentLen = zip.readUInt16LE(at + 32);
    const central = Buffer.from(zip.subarray(at, at + 46 + nameLen + extraLen + commentLen));
    const local = zip.readUInt32LE(at + 42), compressed = zip.readUInt32LE(at + 20);
    assert((zip.readUInt16LE(at + 8) & 8) === 0, "no data descriptors in the demo zip");
    const localLen = 30 + zip.readUInt16LE(local + 26) + zip.readUInt16LE(local + 28) + compressed;
    entries.push({ central, record: zip.subarray(local, local + localLen) });
    at += central.length;
  }
  const records = [], centrals = [];
  let offset = 0;
  for (const e of [...entries].reverse()) {
    e.central.writeUInt32LE(offset, 42);
    records.push(e.record);
    offset += e.record.length;
  }
  for (const e of entries) centrals.push(e.central);
  const cd = Buffer.concat(centrals), tail = Buffer.from(zip.subarray(end, end + 22));
  tail.writeUInt32LE(cd.length, 12); tail.writeUInt32LE(offset, 16);
  return Buffer.concat([...records, cd, tail]);
}

await test("bad input through the page: each case shows its message naming the file, then a good session opens", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    const demo = fs.readFileSync(path.join(dist, "static/demo.zip"));
    const tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let seed = 7;
    const garbage = Buffer.from(Array.from({ length: 3000 }, () => (seed = (seed * 1103515245 + 12345) & 0x7fffffff) & 0xff));
    const cases = [
      ["corrupt.zip", Buffer.from("PK\x03\x04 this zip is damaged \x00\x01\x02"), /corrupt\.zip: not a zip file, or an incomplete one/],
      ["truncated.zip", demo.subarray(0, Math.floor(demo.length * 0.6)), /truncated\.zip: not a zip file, or an incomplete one/],
      ["bomb.zip", zipOf([{ name: "0.obj", data: Buffer.from([3, 0]), declared: 1536 * 1024 * 1024 }]), /bomb\.zip › 0\.obj: inflates to more than 1024 MiB.*zip bomb/],
      ["nan.zip", zipOf([{ name: "0.obj", data: Buffer.from(tri) }, { name: "1.obj", data: Buffer.from("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n") }]), /nan\.zip › 1\.obj, line 2/],
      ["inf.obj", Buffer.from("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"), /inf\.obj, line 3/],
      ["index.obj", Buffer.from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), /index\.obj, line 4/],
      ["empty.zip", zipOf([]), /empty\.zip.*(no snapshots|no mesh)/i],
      ["empty.obj", Buffer.alloc(0), /empty\.obj/],
      ["notes.zip", zipOf([{ name: "readme.txt", data: Buffer.from("hello") }]), /notes\.zip.*(no snapshots|no mesh)/i],
      ...["obj", "ply", "stl", "glb", "gltf"].map((ext) => [`garbage.${ext}`, garbage, new RegExp(`garbage\\.${ext}`)]),
    ];
    for (const [name, bytes, want] of cases) {
      fixtures.set(`/fixtures/bad/${name}`, bytes);
      const s = await afterJob(page, () => dropFiles(page, [{ name, url: `/fixtures/bad/${name}` }]), ["error"], 60000);
      assert(want.test(s.error), `${name}: ${s.error}`);
      assert(s.snapshots === 25 && s.levels === 25, `${name}: the demo stays on screen (${s.snapshots})`);
      const line = await page.textContent("#status-line");
      assert(line.includes(name), `${name}: the message is on the page: ${line}`);
      console.log(`     ${s.error.slice(0, 150)}`);
    }
    await page.screenshot({ path: path.join(out, "bad-input.png") });
    // One snapshot is not an error: a one-step summary.
    fixtures.set("/fixtures/bad/one.obj", Buffer.from(tri));
    const one = await afterJob(page, () => dropFiles(page, [{ name: "one.obj", url: "/fixtures/bad/one.obj" }]));
    assert(one.snapshots === 1 && one.levels === 1 && one.error === null, `one snapshot: ${JSON.stringify(one)}`);
    // And a good session opens after all of it.
    const good = await afterJob(page, () => dropFiles(page, [{ name: "demo.zip", url: "/static/demo.zip" }]));
    assert(good.snapshots === 25 && good.levels === 25 && good.error === null, "the demo opens again");
    await drawn(page);
  } finally { await browser.close(); }
});

await test("a failed ?url= offers the demo, and controls wait for a session", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl&url=missing.zip");
  try {
    const s = await waitFirstJob(page, ["error"], 60000);
    assert(/missing\.zip/.test(s.error) && /404/.test(s.error), `the error names the download: ${s.error}`);
    await page.waitForFunction(() => window.threedflow.layout() && window.threedflow.layout().demoButton);
    const demo = (await layoutOf(page)).demoButton;
    await page.screenshot({ path: path.join(out, "failed-url.png") });
    const r = await afterJob(page, () => page.mouse.click(...center(demo)));
    assert(r.snapshots === 25, `the demo button opens the demo: ${JSON.stringify(r)}`);
  } finally { await browser.close(); }
});

await test("dropping a zip, then several snapshot files, opens them; a drag shows the drop target", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    // Files dragged over the page: the drop target shows until they leave.
    await page.evaluate(() => {
      const dt = new DataTransfer(); dt.items.add(new File(["x"], "a.obj"));
      const c = document.getElementById("threedflow_canvas");
      for (const type of ["dragenter", "dragover"]) c.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
    });
    await waitFor(page, (s) => s.dropTarget, "the drop target", 10000);
    await page.screenshot({ path: path.join(out, "drop-target.png") });
    await page.evaluate(() => document.getElementById("threedflow_canvas")
      .dispatchEvent(new DragEvent("dragleave", { dataTransfer: new DataTransfer(), bubbles: true, cancelable: true })));
    await waitFor(page, (s) => !s.dropTarget, "the drop target gone", 10000);
    // Two loose OBJ snapshots.
    const quad = (z) => `v 0 0 0\nv 1 0 0\nv 1 1 ${z}\nv 0 1 0\nf 1 2 3 4\n`;
    let s = await afterJob(page, () => dropFiles(page, [{ name: "b/10.obj", text: quad(0.5) }, { name: "b/9.obj", text: quad(0) }]), ["ready"], 30000);
    assert(s.snapshots === 2 && s.levels === 2, `two dropped files make a 2-snapshot session: ${JSON.stringify(s)}`);
    assert(s.workerReaders === 1, `loose files are read by the worker alone: ${s.workerReaders}`);
    // Once idle after that summary, the worker starts the helpers of the next read.
    s = await waitFor(page, (st) => st.workerSpares >= 2, "the next read's helpers started ahead", 30000);
    // A zip, and its first step drawn (the figures of the step on screen follow it).
    s = await afterDraw(page, () => afterJob(page, () => dropFiles(page, [{ name: "dropped.zip", url: "static/demo.zip" }]), ["ready"], 60000));
    assert(s.snapshots === 25, `the dropped zip opened: ${JSON.stringify(s)}`);
    // A zip is inflated and parsed by the worker's helpers, at least two: those started
    // ahead.
    assert(s.workerReaders >= 2, `the zip was read by helper workers: ${s.workerReaders}`);
    assert(s.workerWarmReaders === s.workerReaders, `the helpers started ahead read it: ${s.workerWarmReaders} of ${s.workerReaders}`);
    // The same entries written in the reverse order: the worker's windows of the file
    // then hold one snapshot each; the session is the same.
    fixtures.set("/fixtures/reversed.zip", reversedZip(fs.readFileSync(path.join(dist, "static/demo.zip"))));
    const r = await afterDraw(page, () => afterJob(page, () => dropFiles(page, [{ name: "reversed.zip", url: "/fixtures/reversed.zip" }]), ["ready"], 60000));
    assert(r.snapshots === 25 && r.levels === s.levels && r.faces === s.faces && r.workerReaders >= 2,
      `the reversed zip reads as the zip: ${JSON.stringify(r)} against ${JSON.stringify(s)}`);
  } finally { await browser.close(); }
});

await test("cancel stops a load and the page stays usable", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    const first = await waitFirstJob(page);
    // Both requests reach the page before its next frame: the load starts, then is cancelled.
    await page.evaluate(() => { window.threedflow.load("static/demo.zip"); window.threedflow.cancel(); });
    let s = await waitFor(page, (s) => s.job > first.job && s.phase === "cancelled", "the cancel", 20000);
    assert(s.state === "ready" && s.snapshots === 25, `after cancel: ${JSON.stringify(s)}`);
    // The fresh worker summarizes again (it adopted the page's session).
    s = await afterJob(page, () => page.evaluate(() => window.threedflow.load("static/demo.zip")), ["ready"], 60000);
    assert(s.snapshots === 25 && s.phase !== "cancelled", `loads again after cancel: ${JSON.stringify(s)}`);
  } finally { await browser.close(); }
});

if (fixtures.has("/fixtures/big.zip")) {
  await test("cancel in every phase keeps the session on screen whole and usable", async () => {
    const { browser, page } = await open(WEBGL, "?renderer=webgl");
    try {
      await waitFirstJob(page);
      const phases = [["downloading", "slow/big.zip"], ["reading", "fixtures/big.zip"],
        ["building the dependency graph", "fixtures/big.zip"], ["summarizing", "fixtures/big.zip"],
        ["building the levels of detail", "fixtures/big.zip"]];
      for (const [i, [phase, url]] of phases.entries()) {
        // Cancel from the status event that announces the phase (the page acts on the
        // cancel before anything else the worker sends).
        await page.evaluate((want) => {
          window.__cancelledIn = null;
          const on = (e) => {
            if (e.detail.phase.startsWith(want)) {
              window.removeEventListener("threedflow-status", on);
              window.__cancelledIn = e.detail.phase;
              window.threedflow.cancel();
            }
          };
          window.addEventListener("threedflow-status", on);
        }, phase);
        const before = (await status(page)).job;
        await page.evaluate((u) => window.threedflow.load(u), url);
        const s = await waitFor(page, (s) => s.job > before && (s.phase === "cancelled" || s.snapshots !== 25 || s.state === "error"),
          `the cancel while ${phase}`, 120000);
        const where = await page.evaluate(() => window.__cancelledIn);
        assert(where && where.startsWith(phase), `cancelled while '${phase}': seen '${where}', ${JSON.stringify(s)}`);
        assert(s.state === "ready" && s.phase === "cancelled" && s.snapshots === 25 && s.levels === 25 && s.error === null,
          `the demo survives a cancel while ${phase}: ${JSON.stringify(s)}`);
        // Still usable: a step can be selected and the summary exported.
        const [lv, st] = [3 + (i % 2), i % 3]; // another step each time
        const sel = await afterDraw(page, () => page.evaluate(([l, s]) => window.threedflow.select(l, s), [lv, st]));
        assert(sel.level === lv && sel.step === st && sel.faces > 0, `select after cancel: ${JSON.stringify(sel)}`);
        const exp = (await layoutOf(page)).exportButton;
        const dl = await download(page, () => page.mouse.click(...center(exp)));
        const json = JSON.parse(dl.bytes.toString());
        assert(json.snapshots.length === 25, `the export after the cancel is the demo's: ${json.snapshots.length} snapshots`);
        console.log(`     cancelled while ${where}: the demo stayed (level ${lv} step ${st + 1} selected, summary.json exported)`);
      }
      await page.screenshot({ path: path.join(out, "cancel-phases.png") });
    } finally { await browser.close(); }
  });
} else {
  console.log("skip cancel in every phase (no tests/browser/out/big.zip: run scripts/browser-test.sh)");
}

if (fixtures.has("/fixtures/big.zip")) {
  await test("a big step's highlight and a level's measure are made by the worker, alike the page's own", async () => {
    // The same steps in two pages: one where the worker makes big steps' highlights (the
    // default), one where the page makes every highlight itself (?marks=page).
    // The levels' quality measures too (?quality=page: made on the page).
    const steps = [[4, 1], [4, 2], [8, 2], [12, 7], [4, 1]];
    const shots = {}, measures = {};
    for (const mode of ["worker", "page"]) {
      const q = `?renderer=webgl&url=fixtures/big.zip${mode === "page" ? "&marks=page&quality=page" : ""}`;
      const { browser, page, logs } = await open(WEBGL, q);
      try {
        await waitFirstJob(page);
        let s = await drawn(page);
        shots[mode] = [];
        measures[mode] = [];
        for (const [lv, st] of steps) {
          s = await afterDraw(page, () => page.evaluate(([l, k]) => window.threedflow.select(l, k), [lv, st]));
          assert(s.level === lv && s.step === st && s.stepAdded > 0, `level ${lv} step ${st + 1} drawn: ${JSON.stringify(s)}`);
          // The measure of a level shown, once it is made (the worker's comes a frame later).
          const m = await waitFor(page, (t) => t.quality !== null && t.quality.steps === lv - 1, `level ${lv}'s measure`, 60000);
          measures[mode].push(JSON.stringify(m.quality));
          const view = rectOf((await layoutOf(page)).view);
          shots[mode].push(PNG.sync.read(await page.screenshot({ clip: view, path: path.join(out, `marks-${mode}-${lv}-${st}.png`) })));
          if (mode === "worker" && lv === 4 && st === 1 && s.marksAhead === 0) {
            // With step 2 on screen, the worker makes step 3's highlight ahead.
            s = await waitFor(page, (s) => s.marksAhead >= 1, "the next step's highlight made ahead", 60000);
          }
        }
        // The session went through the page's sliced decoding (a slice at least each to
        // copy and decode; that any slice size decodes the same session is
        // tests/engine.rs's).
        assert(s.sessionOnPage && s.decodeSlices >= 2 && s.decodeSeconds >= 0, `decoded in slices: ${s.decodeSlices} in ${s.decodeSeconds} s`);
        const made = (await status(page)).qualityFromWorker;
        assert(mode === "worker" ? made >= 3 : made === 0, `levels measured by the worker: ${made} (${mode})`);
        if (mode === "worker") {
          assert(s.marksFromWorker >= 4 && s.marksAhead >= 1 && s.marksSeconds > 0,
            `the worker made the highlights: ${s.marksFromWorker} (${s.marksAhead} ahead), ${s.marksSeconds}`);
        } else {
          assert(s.marksFromWorker === 0, `?marks=page: the page made them all (${s.marksFromWorker} from the worker)`);
        }
        const warned = logs.filter((l) => l.includes("could not make a step's highlight") || l.includes("panicked"));
        assert(warned.length === 0, `no fallback or panic: ${warned.join(" | ")}`);
        console.log(`     ${mode}: ${s.marksFromWorker} highlights made by the worker, ${s.marksAhead} of them ahead (the last in ${(s.marksSeconds || 0).toFixed(3)} s)`);
      } finally { await browser.close(); }
    }
    steps.forEach(([lv], i) => assert(measures.worker[i] === measures.page[i],
      `level ${lv}: the worker's measure is the page's: ${measures.worker[i]} against ${measures.page[i]}`));
    steps.forEach(([lv, st], i) => {
      const [a, b] = [shots.worker[i], shots.page[i]];
      assert(a.width === b.width && a.height === b.height, `level ${lv} step ${st + 1}: views of one size`);
      const differ = pixelsDiffering(a, b);
      assert(differ === 0, `level ${lv} step ${st + 1}: ${differ} pixels differ between the worker's highlight and the page's`);
    });
    console.log(`     ${steps.length} steps drawn alike, pixel for pixel, with either highlight`);
  });
}

await test("a session the page does not hold: the worker draws its steps alike the page's, and a tool brings the session", async () => {
  // The demo in two pages: its steps drawn by the worker (?steps=worker: the page keeps
  // the session's encoding and does not decode it, as for a big session) and by the page.
  const steps = [[4, 1, {}], [8, 2, { wireframe: true }], [8, 2, { show: "change" }],
    [12, 7, { show: "before", wireframe: false }], [25, 3, { show: "after", highlight: "multi", rescale: "level" }], [1, 0, { rescale: "step" }]];
  const shots = {}, radius = {};
  for (const mode of ["worker", "page"]) {
    // One camera for both (the page frames its own first step in the first frame, for
    // the view's size before the layout settles; the worker's comes a few frames later).
    const { browser, page, logs } = await open(WEBGL, `?renderer=webgl&steps=${mode}#cam=0.6,0.45,1.7,0.46,0.42,0.51`);
    try {
      let s = await waitFirstJob(page);
      s = await waitFor(page, (t) => t.drawnVersion > 0 && t.drawnVersion === t.meshVersion && t.camera.distance === 1.7,
        "the first step drawn, from the link's camera", 60000);
      // Framed on the new session's first step (its size sets the zoom's bounds), not on
      // what was drawn before it came.
      radius[mode] = s.camera.modelRadius;
      assert(s.sessionOnPage === (mode === "page"), `${mode}: the session on the page: ${s.sessionOnPage}`);
      assert(mode === "page" || s.decodeSlices === null, `${mode}: nothing decoded: ${s.decodeSlices}`);
      // The worker drew the first step as soon as it had summarized, and it came with the
      // summary: no request in between.
      assert(s.stepsWithSummary === (mode === "worker" ? 1 : 0) && s.stepsFromWorker === (mode === "worker" ? 1 : 0),
        `${mode}: the first step came with the summary: ${s.stepsWithSummary} of ${s.stepsFromWorker}`);
      shots[mode] = [];
      for (const [lv, st, set] of steps) {
        s = await afterDraw(page, () => page.evaluate(([l, k, o]) => {
          window.threedflow.set(o);
          window.threedflow.select(l, k);
        }, [lv, st, set]));
        assert(s.level === lv && s.step === st, `${mode}: level ${lv} step ${st + 1} drawn: ${JSON.stringify(s)}`);
        const view = rectOf((await layoutOf(page)).view);
        shots[mode].push(PNG.sync.read(await page.screenshot({ clip: view, path: path.join(out, `steps-${mode}-${lv}-${st}.png`) })));
      }
      if (mode === "worker") {
        assert(s.stepsFromWorker >= steps.length && !s.sessionOnPage, `the worker drew the steps: ${s.stepsFromWorker}`);
        // A summary again, cancelled: the fresh worker takes the page's copy of the session
        // and the summary on screen, and draws the next step.
        const job = s.job;
        await page.evaluate(() => {
          const on = (e) => {
            if (e.detail.state === "summarizing") {
              window.removeEventListener("threedflow-status", on);
              window.threedflow.cancel();
            }
          };
          window.addEventListener("threedflow-status", on);
          window.threedflow.set({ cost: "localized" });
        });
        s = await waitFor(page, (t) => t.job > job && t.phase === "cancelled", "the summary again, cancelled", 30000);
        // The settings go back to what the summary on screen was made with.
        assert(s.cost === "paper", `the cost after the cancel is the summary's: ${s.cost}`);
        const drawnBefore = s.stepsFromWorker;
        s = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 5)));
        assert(s.stepsFromWorker > drawnBefore && s.level === 8 && s.step === 5 && s.state === "ready",
          `after a cancel the new worker draws: ${JSON.stringify(s)}`);
        // With a step on screen the worker draws the next one ahead (for → and Play).
        const ahead = (await waitFor(page, (t) => t.stepsKept >= 1, "the next step drawn ahead", 30000)).stepsAhead;
        s = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 6)));
        assert(s.step === 6 && s.stepsAhead === ahead + 1, `the next step shown as drawn ahead: ${s.stepsAhead} ahead (${ahead} before)`);
        // The hover ring is found on the triangles the worker drew.
        const [cx, cy] = center((await layoutOf(page)).view).map(Math.round);
        await page.mouse.move(cx, cy + 40);
        const hv = await waitFor(page, (t) => t.filter.hover !== null, "the hover ring on the worker's step", 20000);
        assert(!hv.sessionOnPage, `the hover ring without the session on the page: ${JSON.stringify(hv.filter)}`);
        // A summary again, whole: the worker draws the new summary's steps.
        const again = await afterJob(page, () => page.evaluate(() => window.threedflow.set({ cost: "localized" })));
        assert(again.cost === "localized" && !again.sessionOnPage, `summarized again in the worker: ${again.cost}`);
        const before = again.stepsFromWorker;
        s = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 3)));
        assert(s.stepsFromWorker > before && s.step === 3, `the new summary's step drawn by the worker: ${s.stepsFromWorker}`);
        // Compare needs the session: it waits for the session to come to the page, then
        // the uniform run shows.
        await page.evaluate(() => window.threedflow.set({ compare: true }));
        s = await waitFor(page, (t) => t.sessionOnPage && t.compare && t.uniform && t.uniform.faces > 0,
          "Compare, once the session is here", 30000);
        await page.evaluate(() => window.threedflow.set({ compare: false }));
        await waitFor(page, (t) => !t.compare, "Compare off", 20000);
        // The spatial filter on the session now on the page.
        s = await afterDraw(page, () => page.evaluate(([x, y]) => window.threedflow.pick(x, y), [cx, cy + 40]));
        s = await waitFor(page, (t) => t.sessionOnPage && t.filter.regions === 1, "the pick", 30000);
        assert(s.filter.faces > 0 && s.decodeSlices === null && s.notice === null,
          `a region picked, the notice of the session's coming gone: ${JSON.stringify(s.filter)}, ${s.notice}`);
        const more = s.stepsFromWorker;
        s = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 4)));
        assert(s.stepsFromWorker === more, `the page draws from now on: ${s.stepsFromWorker} from the worker`);
        // The levels were measured by the worker, and no summary's first step waited
        // behind a measure (the worker answers in order).
        assert(s.qualityFromWorker >= 3 && s.qualityBeforeFirstStep === 0,
          `the levels' measures came after their summary's first step: ${s.qualityBeforeFirstStep} of ${s.qualityFromWorker} before it`);
      } else {
        assert(s.stepsFromWorker === 0, `?steps=page: the page drew them all (${s.stepsFromWorker})`);
      }
      const warned = logs.filter((l) => l.includes("could not draw a step") || l.includes("panicked"));
      assert(warned.length === 0, `no fallback or panic: ${warned.join(" | ")}`);
      console.log(`     ${mode}: ${s.stepsFromWorker} steps drawn by the worker`);
    } finally { await browser.close(); }
  }
  steps.forEach(([lv, st], i) => {
    const [a, b] = [shots.worker[i], shots.page[i]];
    assert(a.width === b.width && a.height === b.height, `level ${lv} step ${st + 1}: views of one size`);
    const differ = pixelsDiffering(a, b);
    assert(differ === 0, `level ${lv} step ${st + 1}: ${differ} pixels differ between the worker's step and the page's`);
  });
  assert(radius.worker === radius.page && radius.page > 0.5, `framed alike: model radius ${radius.worker} and ${radius.page}`);
  console.log(`     ${steps.length} steps drawn alike, pixel for pixel, by the worker and by the page`);
});

if (fixtures.has("/fixtures/blender.zip")) {
  await test("a session recorded in Blender opens in the page", async () => {
    const { browser, page } = await open(WEBGL, "?renderer=webgl&url=fixtures/blender.zip");
    try {
      const s = await waitFirstJob(page, ["ready"], 120000);
      assert(s.snapshots >= 7 && s.levels === s.snapshots, `recorded session: ${JSON.stringify(s)}`);
      await drawn(page);
      const view = rectOf((await layoutOf(page)).view);
      const st = stats(await page.screenshot({ path: path.join(out, "blender.png") }), view);
      assert(st.std > 8, `the recorded mesh is drawn (std ${st.std.toFixed(1)})`);
      // The whole session in one step shows the strokes the recorder traced.
      const s1 = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(1, 0)));
      assert(s1.strokeSegments >= 12, `recorded strokes drawn at level 1: ${s1.strokeSegments}`);
      await page.screenshot({ path: path.join(out, "blender-strokes.png") });
    } finally { await browser.close(); }
  });
} else {
  console.log("skip a session recorded in Blender opens in the page (no recording: Blender did not run)");
}

await test("touch: one finger orbits, two fingers pinch to zoom", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1200, height: 800 }, { hasTouch: true });
  try {
    await waitFirstJob(page);
    await drawn(page);
    const cdp = await page.context().newCDPSession(page);
    const touch = (type, pts) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: pts.map(([x, y], id) => ({ x, y, id })) });
    const cam = async () => (await status(page)).camera;
    const c0 = await cam();
    // One finger: a horizontal drag across the view, after the finger rests a moment (longer
    // than egui's long-press time: a resting finger must still orbit, as on a loaded machine
    // where the first move comes late).
    await touch("touchStart", [[400, 300]]);
    // Each move is answered by a frame before the next (on a loaded machine a burst of
    // moves could otherwise land in one frame, with the finger already up).
    const frame = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    await frame();
    await page.waitForTimeout(1200);
    await frame();
    for (let i = 1; i <= 10; i++) { await touch("touchMove", [[400 + 20 * i, 300]]); await frame(); }
    await touch("touchEnd", []);
    const c1 = (await waitFor(page, (s) => Math.abs(s.camera.yaw - c0.yaw) > 0.5, "the orbit", 10000)).camera;
    assert(Math.abs(c1.distance - c0.distance) < 1e-3 * c0.distance, `a one-finger drag orbits: ${JSON.stringify({ c0, c1 })}`);
    // Two fingers moving apart: zoom in (the camera comes closer).
    await touch("touchStart", [[450, 300], [550, 300]]);
    await frame();
    for (let i = 1; i <= 10; i++) { await touch("touchMove", [[450 - 10 * i, 300], [550 + 10 * i, 300]]); await frame(); }
    await touch("touchEnd", []);
    const c2 = (await waitFor(page, (s) => s.camera.distance < 0.8 * c1.distance, "the pinch zoom", 10000)).camera;
    console.log(`     orbit ${(c1.yaw - c0.yaw).toFixed(2)} rad; pinch distance ${c1.distance.toFixed(2)} -> ${c2.distance.toFixed(2)}`);
  } finally { await browser.close(); }
});

await test("zoom stays within the model's size; Frame fits the model", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    const view = (await layoutOf(page)).view;
    const [cx, cy] = center(view);
    await page.mouse.click(cx, cy + 40); // engage the wheel
    const c0 = (await status(page)).camera;
    const d0 = c0.distance;
    assert(c0.minDistance >= 0.05 * c0.modelRadius && c0.minDistance < d0 && c0.maxDistance > d0 && c0.maxDistance <= 15 * c0.modelRadius,
      `zoom limits follow the model's size: ${JSON.stringify(c0)}`);
    // Wheel in batches, each answered before the next, until the limit holds.
    const wheelTo = async (dy, atLimit, what) => {
      for (let batch = 0; batch < 12; batch++) {
        for (let i = 0; i < 5; i++) await page.mouse.wheel(0, dy);
        const s = await waitFor(page, () => true, what, 5000);
        if (atLimit(s.camera)) return s.camera;
      }
      throw new Error(`${what}: no limit reached: ${JSON.stringify((await status(page)).camera)}`);
    };
    const near = await wheelTo(-400, (c) => Math.abs(c.distance - c.minDistance) < 1e-6, "zooming in to the limit");
    const far = await wheelTo(400, (c) => Math.abs(c.distance - c.maxDistance) < 1e-5, "zooming out to the limit");
    console.log(`     framed at ${d0.toFixed(3)} (model radius ${c0.modelRadius.toFixed(3)}); zoom stops at ${near.distance.toFixed(3)} and ${far.distance.toFixed(3)}`);
    // Frame brings the model back.
    const f0 = (await status(page)).framed;
    await page.mouse.click(...center((await layoutOf(page)).frameButton));
    const back = await waitFor(page, (s) => s.framed > f0, "Frame", 10000);
    assert(Math.abs(back.camera.distance - d0) < 0.05 * d0, `Frame fits the model again: ${back.camera.distance} vs ${d0}`);
  } finally { await browser.close(); }
});

await test("without WebGPU the WebGL2 path renders", async () => {
  const { browser, page } = await open(WEBGL);
  try {
    const s = await waitFirstJob(page);
    assert(s.renderer === "webgl", `renderer is ${s.renderer}`);
    // SwiftShader draws on the CPU: the page knows it (and redraws progress less often).
    assert(s.software === true, `SwiftShader is not seen as a software renderer: ${JSON.stringify(s)}`);
    await drawn(page);
    const view = rectOf((await layoutOf(page)).view);
    const shot = await page.screenshot({ path: path.join(out, "webgl.png") });
    const st = stats(shot, view);
    assert(st.std > 8 && st.colors > 20, `blank WebGL2 view: std ${st.std}`);
  } finally { await browser.close(); }
});

await test("desktop 1440×900: the coarse rows show, the model fills the view, the legend on the first visit", async () => {
  const { browser, context, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    const s = await waitFirstJob(page);
    await drawn(page);
    const layout = await layoutOf(page);
    const levels = layout.rows.map((r) => r.level);
    const tl = layout.timeline;
    const visible = layout.rows.filter((r) => r.y >= tl.y - 1 && r.y + r.height <= tl.y + tl.height + 1).map((r) => r.level);
    assert(visible.includes(1) && visible.includes(2) && visible.includes(s.level), `rows in sight: ${visible} (selected level ${s.level})`);
    assert(s.legend === true, `the legend shows on the first visit: ${s.legend}`);
    await page.screenshot({ path: path.join(out, "desktop-1440.png") });
    // The model fills the view (the legend, bottom left, is folded for the measure).
    await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ legend: false, highlight: false })));
    const img = PNG.sync.read(await page.screenshot({ path: path.join(out, "desktop-1440-model.png") }));
    const box = modelBox(img, layout.view);
    const fill = Math.max(box.w / layout.view.w, box.h / layout.view.h);
    assert(fill > 0.6, `the model spans ${(fill * 100).toFixed(0)}% of the view (${JSON.stringify(box)} in ${layout.view.w}×${layout.view.h})`);
    console.log(`     rows ${levels[0]}–${levels.at(-1)} in sight; the model spans ${(box.w / layout.view.w * 100).toFixed(0)}% × ${(box.h / layout.view.h * 100).toFixed(0)}% of the view`);
    // A second visit starts with the legend folded.
    const again = await context.newPage();
    await again.goto(`${origin}/?renderer=webgl`);
    const s2 = await waitFirstJob(again);
    assert(s2.legend === false, `the legend is folded on a later visit`);
  } finally { await browser.close(); }
});

await test("phone 390×844 (touch): settings fold away, the view and the timeline take the width", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 390, height: 844 }, { hasTouch: true, isMobile: true, deviceScaleFactor: 1 });
  try {
    const s = await waitFirstJob(page);
    await drawn(page);
    const layout = await layoutOf(page);
    assert(s.sidePanel === false && s.settingsOpen === false, `no side panel on a phone: ${JSON.stringify(s)}`);
    assert(layout.view.w >= 380, `the 3D view takes the width: ${JSON.stringify(layout.view)}`);
    assert(layout.view.h >= 300, `the 3D view is not a strip: ${JSON.stringify(layout.view)}`);
    for (const name of ["settingsButton", "prevStep", "nextStep", "playButton", "coarser", "finer"]) {
      const r = layout[name];
      assert(r, `${name} is on the page: ${Object.keys(layout)}`);
      assert(r.x >= 0 && r.x + r.width <= 390 && r.y >= 0 && r.y + r.height <= 844, `${name} in sight: ${JSON.stringify(r)}`);
      assert(r.height >= 40 && r.width >= 40, `${name} is a thumb-sized target: ${JSON.stringify(r)}`);
    }
    const rows = layout.rows.filter((r) => r.x + r.width <= 391);
    assert(rows.length === layout.rows.length && rows.length > 0, `timeline rows fit the width`);
    await page.screenshot({ path: path.join(out, "phone.png") });
    // A tap on ▶ steps; a tap on Settings opens them over the view.
    await page.touchscreen.tap(...center(layout.nextStep));
    const st = await waitFor(page, (x) => x.step !== s.step || s.step === s.level - 1, "the tap on ▶", 10000);
    assert(st.step === Math.min(s.step + 1, s.level - 1), `▶ moved from ${s.step} to ${st.step}`);
    await page.touchscreen.tap(...center(layout.settingsButton));
    await waitFor(page, (x) => x.settingsOpen, "the settings to open", 10000);
    await page.waitForFunction(() => window.threedflow.layout().settingsWindow);
    const win = (await layoutOf(page)).settingsWindow;
    assert(win.x >= 0 && win.x + win.width <= 390, `the settings fit the phone: ${JSON.stringify(win)}`);
    await page.screenshot({ path: path.join(out, "phone-settings.png") });
  } finally { await browser.close(); }
});

await test("embed mode 800×500: the view, a compact timeline with the coarse rows, a link to the full page", async () => {
  const { browser, page } = await open(WEBGL, "?embed=1&renderer=webgl", { width: 800, height: 500 });
  try {
    const s = await waitFirstJob(page);
    await drawn(page);
    const layout = await layoutOf(page);
    const shot = await page.screenshot({ path: path.join(out, "embed.png") });
    assert(s.sidePanel === false, "embed: no settings panel");
    assert(layout.view.w >= 790, `embed: the view takes the width: ${JSON.stringify(layout.view)}`);
    const tlh = 500 - (layout.view.y + layout.view.h);
    assert(tlh <= 0.3 * 500, `embed: the timeline takes ${tlh} px of 500`);
    assert(layout.rows.some((r) => r.level === 1), `embed: the coarsest row is in sight: ${layout.rows.map((r) => r.level)}`);
    assert(layout.fullPageLink, "embed: a link to the full page");
    const view = stats(shot, rectOf(layout.view));
    assert(view.std > 8, `embed: the mesh is drawn`);
  } finally { await browser.close(); }
});

await test("settings: plain-word weights, a drag changes nothing, a negative value is refused, a change keeps the level and moment", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    let layout = await layoutOf(page);
    const field = layout.weightField1;
    assert(field, "the second weight's field is on the page");
    const sel = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(6, 3)));
    const job0 = sel.job;
    // A drag across the field.
    const [fx, fy] = center(field);
    await page.mouse.move(fx - 20, fy); await page.mouse.down();
    for (let i = 1; i <= 8; i++) await page.mouse.move(fx - 20 + 5 * i, fy);
    await page.mouse.up();
    await page.keyboard.press("Escape");
    await page.mouse.click(layout.view.x + 200, layout.view.y + 200);
    await page.waitForTimeout(500);
    let s = await status(page);
    assert(s.weights[1] === 1 && s.job === job0, `a drag across the field changed nothing: ${JSON.stringify(s.weights)}, job ${s.job}`);
    // A negative value: refused, nothing re-summarized.
    await page.mouse.click(fx, fy);
    await page.keyboard.press("Control+A");
    await page.keyboard.type("-2");
    await page.keyboard.press("Enter");
    await page.waitForTimeout(500);
    s = await status(page);
    assert(s.weights[1] === 1 && s.job === job0, `-2 is refused: ${JSON.stringify(s.weights)}`);
    await page.screenshot({ path: path.join(out, "weight-refused.png") });
    // A valid value: re-summarized, the same level and moment kept.
    await page.mouse.click(fx, fy);
    await page.keyboard.press("Control+A");
    await page.keyboard.type("3");
    const r = await afterJob(page, () => page.keyboard.press("Enter"));
    assert(r.weights[1] === 3, `the weight is applied: ${JSON.stringify(r.weights)}`);
    assert(r.level === 6, `the level is kept after re-summarizing: ${r.level}`);
    console.log(`     weight 1 → 3 re-summarized; level ${r.level} step ${r.step + 1} (was step ${sel.step + 1})`);
  } finally { await browser.close(); }
});

await test("colours: each highlight mode, picked in the settings, changes the view; signed tells out from in", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ legend: false, strokes: false })));
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(1, 0)));
    const view = rectOf((await layoutOf(page)).view);
    const count = (img, pred) => {
      let n = 0;
      for (let y = Math.floor(view.y + 60); y < view.y + view.height; y += 2)
        for (let x = Math.floor(view.x); x < view.x + view.width; x += 2) {
          const i = (y * img.width + x) * 4;
          if (pred(img.data[i], img.data[i + 1], img.data[i + 2])) n++;
        }
      return n;
    };
    const shots = {};
    for (const [mode, control] of [["off", "highlightOff"], ["gold", "highlightGold"], ["gyw", "highlightGyw"],
      ["multi", "highlightMulti"], ["signed", "highlightSigned"], ["matcap", "highlightMatcap"]]) {
      const at = (await layoutOf(page))[control];
      assert(at, `the ${mode} radio is in the settings`);
      const s = await afterDraw(page, () => page.mouse.click(...center(at)));
      assert(s.highlight === mode, `clicking ${control} chose ${mode}: ${s.highlight}`);
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
      shots[mode] = PNG.sync.read(await page.screenshot({ path: path.join(out, `highlight-${mode}.png`) }));
    }
    for (const mode of ["gold", "gyw", "multi", "signed", "matcap"]) {
      const d = diffFraction(shots.off, shots[mode], view);
      assert(d > 0.01, `${mode} colours the change: ${(100 * d).toFixed(1)}% of the view differs from no colours`);
      if (mode !== "gold") {
        const g = diffFraction(shots.gold, shots[mode], view);
        assert(g > 0.005, `${mode} looks unlike gold: ${(100 * g).toFixed(1)}%`);
      }
    }
    const blue = count(shots.signed, (r, g, b) => b > r + 50 && b > g + 10);
    const orange = count(shots.signed, (r, g, b) => r > b + 80 && r > g + 30);
    const blueOff = count(shots.off, (r, g, b) => b > r + 50 && b > g + 10);
    assert(blue > 200 && blue > 5 * (blueOff + 1), `signed: outward in blue (${blue} samples; ${blueOff} without colours)`);
    assert(orange > 50, `signed: inward in orange (${orange} samples)`);
    // Colour strength over the whole session.
    const r = await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ highlight: "gold", rescale: "session" })));
    assert(r.rescale === "session" && r.highlight === "gold", JSON.stringify(r));
    console.log(`     signed: ${blue} blue and ${orange} orange samples; every mode differs from the others`);
  } finally { await browser.close(); }
});

await test("spatial filter: a click on the model keeps the steps that changed there; shift-click adds, a click beside clears", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ legend: false, strokes: false })));
    const finest = (await status(page)).levels;
    await afterDraw(page, () => page.evaluate((k) => window.threedflow.select(k, Math.floor(k / 2)), finest));
    const layout = await layoutOf(page);
    const view = rectOf(layout.view);
    const plain = PNG.sync.read(await page.screenshot());
    // Whole pixels: a mouse event's position is (a JS pick() may be fractional).
    const [cx, cy] = center(layout.view).map(Math.round);
    // Hovering shows the circle a click would select, on the surface under the pointer.
    await page.mouse.move(cx, cy + 40);
    const h = await waitFor(page, (s) => s.filter.hover !== null, "the hover ring", 20000);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const ringed = PNG.sync.read(await page.screenshot({ path: path.join(out, "filter-hover.png") }));
    const near = { x: cx - 200, y: cy + 40 - 200, width: 400, height: 400 };
    const ringDiff = diffFraction(plain, ringed, near);
    assert(ringDiff > 0.004 && diffFraction(plain, ringed, view) < 0.2,
      `a ring around the pointer, the rest unchanged: ${(100 * ringDiff).toFixed(2)}% near it`);
    assert(h.filter.regions === 0, "hovering selects nothing");
    await page.mouse.move(view.x + 20, view.y + view.height - 20);
    await waitFor(page, (s) => s.filter.hover === null, "no ring beside the model", 20000);
    // A click on the middle of the model.
    const s1 = await afterDraw(page, () => page.mouse.click(cx, cy + 40));
    const f1 = s1.filter;
    assert(f1.regions === 1 && f1.faces > 0, `one region, faces selected: ${JSON.stringify(f1)}`);
    assert(f1.dimmedSteps > 0 && f1.dimmedSteps < finest, `some steps of the finest level left out: ${JSON.stringify(f1)}`);
    const filtered = PNG.sync.read(await page.screenshot({ path: path.join(out, "filter.png") }));
    const d = diffFraction(plain, filtered, view);
    assert(d > 0.05, `the mesh outside the region is greyed: ${(100 * d).toFixed(1)}% of the view changed`);
    // The timeline darkens the steps left out.
    const tl = rectOf(layout.timeline);
    const dark = stats(PNG.sync.write(filtered), tl).mean, light = stats(PNG.sync.write(plain), tl).mean;
    assert(dark < light - 1, `the timeline is darker where steps are left out: ${dark.toFixed(1)} vs ${light.toFixed(1)}`);
    // → visits only the steps the filter lets through.
    await afterDraw(page, () => page.evaluate((k) => window.threedflow.select(k, 0), finest));
    let visited = [];
    for (let i = 0; i < finest; i++) {
      // Each → that moves draws another step; past the last step let through, none comes.
      const s = await afterDraw(page, () => page.keyboard.press("ArrowRight"), 15000).catch(() => null);
      if (!s) break;
      visited.push(s.step);
    }
    assert(visited.length <= finest - f1.dimmedSteps, `→ skipped the steps left out: visited ${visited} with ${f1.dimmedSteps} of ${finest} dimmed`);
    assert(visited.some((st, i) => st - (i ? visited[i - 1] : 0) > 1), `→ jumped over a step: ${visited}`);
    // Shift-click adds a second region.
    await page.keyboard.down("Shift");
    const s2 = await afterDraw(page, () => page.mouse.click(cx - 60, cy + 80));
    await page.keyboard.up("Shift");
    assert(s2.filter.regions === 2 && s2.filter.faces >= f1.faces, `shift-click adds: ${JSON.stringify(s2.filter)}`);
    // A click beside the model clears.
    const s3 = await afterDraw(page, () => page.mouse.click(view.x + 20, view.y + view.height - 20));
    assert(s3.filter.regions === 0 && s3.filter.dimmedSteps === 0 && s3.filter.faces === 0, `cleared: ${JSON.stringify(s3.filter)}`);
    // The same through the JS API (on the step the click was on), and Clear in the settings.
    await afterDraw(page, () => page.evaluate((k) => window.threedflow.select(k, Math.floor(k / 2)), finest));
    const s4 = await afterDraw(page, () => page.evaluate(([x, y]) => window.threedflow.pick(x, y), [cx, cy + 40]));
    assert(s4.filter.regions === 1 && s4.filter.faces === f1.faces, `pick() does what the click did: ${JSON.stringify(s4.filter)} vs ${JSON.stringify(f1)}, steps ${s1.level}/${s1.step} ${s4.level}/${s4.step}, camera ${JSON.stringify(s1.camera)} ${JSON.stringify(s4.camera)}`);
    const clear = (await layoutOf(page)).clearFilterButton;
    const s5 = await afterDraw(page, () => page.mouse.click(...center(clear)));
    assert(s5.filter.regions === 0, `Clear the filter: ${JSON.stringify(s5.filter)}`);
    console.log(`     ${f1.faces} faces within ${f1.radius.toFixed(3)}; ${f1.dimmedSteps} of ${finest} steps left out; pick took ${f1.pickMs.toFixed(1)} ms`);
  } finally { await browser.close(); }
});

{
  await test("annotation filter: the strokes slider keeps the strokes of the edits that change the mesh most", async () => {
    const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
    try {
      await waitFirstJob(page);
      await drawn(page);
      const all = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(1, 0)));
      assert(all.strokeSegments > 0 && all.annotations === 1, `level 1 draws every stroke: ${all.strokeSegments}`);
      // The slider, dragged to its left end with the pointer: no strokes.
      const sl = (await layoutOf(page)).strokesKept;
      const none = await afterDraw(page, async () => {
        await page.mouse.move(sl.x + sl.width * 0.3, sl.y + sl.height / 2);
        await page.mouse.down();
        await page.mouse.move(sl.x - 200, sl.y + sl.height / 2, { steps: 5 });
        await page.mouse.up();
      });
      assert(none.annotations === 0 && none.strokeSegments === 0, `0 %: no strokes: ${none.annotations} ${none.strokeSegments}`);
      const half = await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ annotations: 0.5 })));
      assert(half.strokeSegments > 0 && half.strokeSegments < all.strokeSegments,
        `50 % keeps some strokes: ${half.strokeSegments} of ${all.strokeSegments} segments`);
      await page.screenshot({ path: path.join(out, "strokes-half.png") });
      const bad = await page.evaluate(() => window.threedflow.set({ annotations: 2 }));
      assert(typeof bad === "string" && /annotations/.test(bad), `a share above 1 is refused: ${bad}`);
      console.log(`     level 1: ${all.strokeSegments} stroke segments, ${half.strokeSegments} at 50 %, none at 0 %`);
    } finally { await browser.close(); }
  });
}

await test("centre on edit: the button flies to the step's change, and Follow does it at each step", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    const finest = (await status(page)).levels;
    // A late edit of the finest level: a small stroke on the subdivided model.
    await afterDraw(page, () => page.evaluate((k) => window.threedflow.select(k, k - 3), finest));
    const c0 = (await status(page)).camera;
    const moved = (c) => Math.hypot(...c.target.map((v, i) => v - c0.target[i]));
    await page.mouse.click(...center((await layoutOf(page)).centreButton));
    const near = await waitFor(page, (s) => moved(s.camera) > 0.01 && s.camera.distance <= c0.distance,
      "the flight to the edit", 30000);
    // It comes to rest there (headless, a frame of SwiftShader takes a while).
    let rest = near;
    for (let i = 0; i < 60; i++) {
      await page.waitForTimeout(500);
      const s = await status(page);
      if (s.camera.target.every((v, k) => v === rest.camera.target[k]) && s.camera.distance === rest.camera.distance) break;
      rest = s;
    }
    console.log(`     framed at ${c0.distance.toFixed(3)}; centred on step ${finest - 2}'s edit at ${rest.camera.distance.toFixed(3)}, the target moved ${moved(rest.camera).toFixed(3)}`);
    await page.screenshot({ path: path.join(out, "centre-on-edit.png") });
    // Frame goes back to the whole model; with Follow on, the next step is centred on.
    const f0 = near.framed;
    await page.mouse.click(...center((await layoutOf(page)).frameButton));
    const back = await waitFor(page, (s) => s.framed > f0, "Frame", 10000);
    await page.evaluate(() => window.threedflow.set({ follow: true }));
    const s = await afterDraw(page, () => page.keyboard.press("ArrowRight"));
    assert(s.follow === true, "status().follow");
    await waitFor(page, (s) => Math.hypot(...s.camera.target.map((v, i) => v - back.camera.target[i])) > 0.01,
      "Follow centres on the next step", 20000);
  } finally { await browser.close(); }
});

await test("mirror view: the back of the model beside the front, turning with it", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    const before = await layoutOf(page);
    await page.evaluate(() => window.threedflow.set({ mirror: true, legend: false }));
    await page.waitForFunction(() => window.threedflow.layout().mirrorView && window.threedflow.status().mirror);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const l = await layoutOf(page);
    assert(Math.abs(l.view.w - before.view.w / 2) < 2 && Math.abs(l.mirrorView.width - before.view.w / 2) < 2,
      `the view and the mirror share the width: ${JSON.stringify(l.view)} ${JSON.stringify(l.mirrorView)}`);
    const img = await page.screenshot({ path: path.join(out, "mirror.png") });
    const front = stats(img, rectOf(l.view)), back = stats(img, rectOf(l.mirrorView));
    assert(front.std > 8 && back.std > 8, `both views draw the model: ${front.std.toFixed(1)} ${back.std.toFixed(1)}`);
    // A drag on the front turns the back with it.
    const a = PNG.sync.read(img);
    const [cx, cy] = center(l.view).map(Math.round);
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    for (let i = 1; i <= 6; i++) { await page.mouse.move(cx + 15 * i, cy); await waitFor(page, () => true, "a frame", 5000); }
    await page.mouse.up();
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const b = PNG.sync.read(await page.screenshot());
    const moved = diffFraction(a, b, rectOf(l.mirrorView));
    assert(moved > 0.02, `the mirror turned with the drag: ${(100 * moved).toFixed(1)}% of it changed`);
    await page.evaluate(() => window.threedflow.set({ mirror: false }));
    await page.waitForFunction(() => !window.threedflow.layout().mirrorView);
  } finally { await browser.close(); }
});

await test("change view: Before, Change, After; the selected step's coverage runs through every row", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    // A step that changes part of the mesh (not a subdivision of all of it).
    let after = null;
    for (let k = 5; k >= 0 && !after; k--) {
      const s = await afterDraw(page, () => page.evaluate((k) => window.threedflow.select(6, k), k));
      if (s.stepAdded > 0 && s.stepAdded < s.faces / 2) after = s;
    }
    assert(after, "a step of level 6 that changes part of the mesh");
    const l = await layoutOf(page);
    const a = PNG.sync.read(await page.screenshot());
    const c = await afterDraw(page, () => page.mouse.click(...center(l.changeButton)));
    assert(c.show === "change" && !c.before, `the Change button shows the change: ${c.show}`);
    const want = c.stepAdded > 0 ? c.stepAdded : c.stepDeleted;
    assert(c.faces === want && c.faces < after.faces,
      `Change draws the step's ${want} faces only (after draws ${after.faces}): ${c.faces}`);
    const b = PNG.sync.read(await page.screenshot({ path: path.join(out, "change-view.png") }));
    assert(diffFraction(a, b, rectOf(l.view)) > 0.02, "the change alone looks unlike the whole mesh");
    const bf = await afterDraw(page, () => page.mouse.click(...center(l.beforeButton)));
    assert(bf.show === "before" && bf.before, "Before");
    const af = await afterDraw(page, () => page.mouse.click(...center(l.afterButton)));
    assert(af.show === "after" && af.faces === after.faces, "After again");
    // The coverage band: through every row in sight, its edges where the step is.
    const lay = await layoutOf(page);
    const rows = lay.rows;
    assert(lay.coverage && lay.coverage.y <= rows[0].y + 1 &&
      lay.coverage.y + lay.coverage.height >= rows[rows.length - 1].y + rows[rows.length - 1].height - 1,
      `the band runs through the rows: ${JSON.stringify(lay.coverage)}`);
    // On the top row (the whole session, one step) the band tints only the step's part.
    const img = PNG.sync.read(await page.screenshot({ path: path.join(out, "coverage.png") }));
    const top = rows[0], y = Math.round(top.y + top.height / 2);
    const px = (x) => { const i = (y * img.width + Math.round(x)) * 4; return [img.data[i], img.data[i + 1], img.data[i + 2]]; };
    const inBand = px(lay.coverage.x + lay.coverage.width / 2);
    const outside = [top.x + 3, top.x + top.width - 3].filter((x) => x < lay.coverage.x - 2 || x > lay.coverage.x + lay.coverage.width + 2).map(px);
    assert(outside.length > 0 && outside.every((o) => inBand[0] - o[0] > 8 && inBand[0] > inBand[2] + 8),
      `the band tints level 1 where the step is: ${inBand} vs ${JSON.stringify(outside)}`);
    // Another step moves it.
    const before = lay.coverage.x;
    await afterDraw(page, () => page.evaluate((k) => window.threedflow.select(6, k === 0 ? 5 : 0), after.step));
    const moved = (await layoutOf(page)).coverage;
    assert(Math.abs(moved.x - before) > 2, `the band follows the selection: ${before} → ${moved.x}`);
  } finally { await browser.close(); }
});

await test("warp: a new step morphs from before to after over the set time", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1200, height: 800 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 2)));
    const l = await layoutOf(page);
    // As a visitor: the settings' checkbox.
    await page.mouse.click(...center(l.interpolateBox));
    await waitFor(page, (s) => s.interpolate === true, "interpolate on", 10000);
    await page.evaluate(() => window.threedflow.set({ warpMs: 5000 }));
    await waitFor(page, (s) => s.warpMs === 5000, "warpMs", 10000);
    await page.keyboard.press("ArrowRight");
    const mid = await waitFor(page, (s) => s.step === 3 && s.warp > 0 && s.warp < 0.6, "the warp under way", 20000);
    const m = PNG.sync.read(await page.screenshot({ path: path.join(out, "warp-mid.png") }));
    const end = await waitFor(page, (s) => s.step === 3 && s.warp === 1, "the warp at its end", 30000);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const e = PNG.sync.read(await page.screenshot({ path: path.join(out, "warp-end.png") }));
    const midVsEnd = diffFraction(m, e, rectOf(l.view));
    assert(midVsEnd > 0.002, `mid-warp (${mid.warp.toFixed(2)}) differs from its end: ${(100 * midVsEnd).toFixed(2)}%`);
    assert(end.faces > 0 && end.stepAdded > 0, "the step adds faces");
    // Off: a new step jumps (no warp plays).
    await page.evaluate(() => window.threedflow.set({ interpolate: false }));
    await afterDraw(page, () => page.keyboard.press("ArrowRight"));
    const off = await status(page);
    assert(off.interpolate === false && off.warp === 1, `no warp when off: ${off.warp}`);
  } finally { await browser.close(); }
});

await test("compare with uniform intervals: the same number of steps cut evenly, beside the summary", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(6, 1)));
    const before = await layoutOf(page);
    const s = await afterDraw(page, () => page.mouse.click(...center(before.compareBox)));
    assert(s.compare === true && s.uniform && s.uniform.steps === 6 && s.uniform.step === 1,
      `the uniform run beside step 2 of 6: ${JSON.stringify(s.uniform)}`);
    const l = await layoutOf(page);
    assert(l.compareView && Math.abs(l.view.w - before.view.w / 2) < 2, "the views share the width");
    const img = await page.screenshot({ path: path.join(out, "compare.png") });
    const left = stats(img, rectOf(l.view)), right = stats(img, rectOf(l.compareView));
    assert(left.std > 8 && right.std > 8, `both sides draw the model: ${left.std.toFixed(1)} ${right.std.toFixed(1)}`);
    assert(s.uniform.faces > 0, "the uniform side draws faces");
    // A click on a run of the uniform row selects the step beside it.
    assert(l.uniformRow, "the uniform row under the strip");
    const r = l.uniformRow;
    const t = await afterDraw(page, () => page.mouse.click(Math.round(r.x + r.width * 0.95), Math.round(r.y + r.height / 2)));
    assert(t.step === 5 && t.uniform.step === 5, `the last run selects the last step: ${t.step} ${JSON.stringify(t.uniform)}`);
    // The level's quality measure, as `threedflow quality static/demo.zip --steps 6` gives
    // it for level 7 (6 steps of edits): dispersion 0.1760 against 0.1847 uniform.
    const q = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(7, 2)));
    assert(q.quality && q.quality.steps === 6 && Math.abs(q.quality.summary.dispersion - 0.1760) < 1e-4 &&
      Math.abs(q.quality.uniform.dispersion - 0.1847) < 1e-4, `status().quality: ${JSON.stringify(q.quality)}`);
    // A finer level cuts finer; off, the view is whole again.
    const f = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(12, 4)));
    assert(f.uniform.steps === 12 && f.uniform.step === 4, `12 runs: ${JSON.stringify(f.uniform)}`);
    await page.evaluate(() => window.threedflow.set({ compare: false }));
    await page.waitForFunction(() => !window.threedflow.layout().compareView && !window.threedflow.layout().uniformRow);
    assert((await status(page)).uniform === null, "no uniform run when off");
  } finally { await browser.close(); }
});

await test("the artist's view: the camera looks at each step as the sidecar's view matrix says", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1200, height: 800 });
  try {
    await waitFirstJob(page);
    // A cube, then three edits, each snapshot with the view the artist had (a world → view
    // matrix, row by row, as the Blender recorder writes it).
    const v = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]];
    const faces = "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    const eyes = [[6, 0, 1], [0, -6, 2], [-4, 4, 3], [3, 3, -4]];
    const sub = (a, b) => a.map((x, i) => x - b[i]);
    const dot = (a, b) => a.reduce((s, x, i) => s + x * b[i], 0);
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const unit = (a) => a.map((x) => x / Math.hypot(...a));
    const files = [];
    const dirs = [];
    eyes.forEach((eye, k) => {
      const pos = v.map((p, i) => (i === k + 2 ? p.map((x) => x * 1.6) : p));
      const obj = pos.map((p) => `v ${p.join(" ")}`).join("\n") + "\n" + faces;
      const f = unit(sub([0, 0, 0], eye)), sv = unit(cross(f, [0, 0, 1])), u = cross(sv, f);
      const view = [[...sv, -dot(sv, eye)], [...u, -dot(u, eye)], [...f.map((x) => -x), dot(f, eye)], [0, 0, 0, 1]];
      files.push({ name: `000${k}.obj`, text: obj });
      files.push({ name: `000${k}.json`, text: JSON.stringify({ tool: "sculpt.brush_stroke", view }) });
      dirs.push(f.map((x) => -x));
    });
    await afterJob(page, () => dropFiles(page, files));
    const s0 = await drawn(page);
    assert(s0.artistViews === 4 && s0.snapshots === 4, `4 snapshots with a view: ${s0.artistViews}`);
    const l = await layoutOf(page);
    await page.mouse.click(...center(l.artistViewBox));
    await waitFor(page, (s) => s.artistView === true, "artist's view on", 10000);
    const seen = new Set();
    for (let step = 0; step < 4; step++) {
      const s = await afterDraw(page, () => page.evaluate((st) => window.threedflow.select(4, st), step));
      const c = s.camera;
      const d = [Math.cos(c.pitch) * Math.cos(c.yaw), Math.cos(c.pitch) * Math.sin(c.yaw), Math.sin(c.pitch)];
      const k = dirs.findIndex((w) => dot(w, d) > 0.9999);
      assert(k >= 0, `step ${step}: the camera looks along a recorded view: ${JSON.stringify(c)}`);
      seen.add(k);
    }
    assert(seen.size === 4, `each step its own snapshot's view: ${[...seen]}`);
    await page.screenshot({ path: path.join(out, "artist-view.png") });
    // An orbit is the visitor's until the next step.
    await page.evaluate(() => window.threedflow.set({ artistView: false }));
    const off = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(4, 0)));
    assert(off.artistView === false, "off");
  } finally { await browser.close(); }
});

await test("cost: 'spread of the step' summarizes again with the localized cost, and summary.json says so", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(7, 2)));
    const paper = await status(page);
    assert(paper.cost === "paper", "the paper's cost by default");
    const l = await layoutOf(page);
    const s = await afterJob(page, () => page.mouse.click(...center(l.costLocalized)));
    assert(s.cost === "localized" && s.level === 7, `re-summarized at the same level: ${s.cost} ${s.level}`);
    const q = (await waitFor(page, (t) => t.quality !== null && t.job === s.job, "the level's measure", 20000)).quality;
    assert(q.uniform.dispersion === paper.quality.uniform.dispersion, "the uniform side does not depend on the cost");
    const dl = await download(page, async () => page.mouse.click(...center((await layoutOf(page)).exportButton)));
    const json = JSON.parse(dl.bytes.toString());
    assert(json.cost === "localized", `summary.json records the cost: ${json.cost}`);
    const back = await afterJob(page, () => page.evaluate(() => window.threedflow.set({ cost: "paper" })));
    assert(back.cost === "paper", "and back");
    console.log(`     level 7 dispersion: paper ${paper.quality.summary.dispersion.toFixed(4)}, localized ${q.summary.dispersion.toFixed(4)}, uniform ${q.uniform.dispersion.toFixed(4)}`);
  } finally { await browser.close(); }
});

await test("timeline: a drag along a row scrubs through its steps", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1440, height: 900 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    // Start elsewhere (level 6), so that every wait below is for the drag's own effect.
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(6, 0)));
    const row = (await layoutOf(page)).rows.find((r) => r.level === 8);
    assert(row, "level 8's row is in sight");
    const y = row.y + row.height / 2;
    await page.mouse.move(row.x + 3, y);
    await page.mouse.down();
    const steps = [];
    for (let i = 1; i <= 8; i++) {
      await page.mouse.move(row.x + 3 + (i * (row.width - 6)) / 8, y, { steps: 2 });
      const s = await waitFor(page, (s) => s.level === 8, "the drag's selection", 10000);
      steps.push(s.step);
    }
    await page.mouse.up();
    const last = await waitFor(page, (s) => s.level === 8 && s.step === 7, "the last step of level 8", 10000);
    assert(new Set(steps).size >= 3, `the drag went through the steps: ${steps}`);
    console.log(`     scrubbed through steps ${[...new Set(steps)].map((x) => x + 1).join(", ")} of level ${last.level}`);
  } finally { await browser.close(); }
});

await test("screenshot: saved at once, the 3D view only, and said so", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    const layout = await layoutOf(page);
    // Click, then do not move the pointer: the download must come anyway.
    const png = await download(page, () => page.mouse.click(...center(layout.screenshotButton)));
    const img = PNG.sync.read(png.bytes);
    assert(png.name === "3dflow.png", png.name);
    assert(Math.abs(img.width - layout.view.w) <= 2 && Math.abs(img.height - layout.view.h) <= 2,
      `the PNG is the 3D view: ${img.width}×${img.height} vs ${layout.view.w}×${layout.view.h}`);
    const s = await waitFor(page, (s) => s.notice && s.notice.startsWith("saved 3dflow.png"), "the notice", 10000);
    console.log(`     ${s.notice}`);
  } finally { await browser.close(); }
});

await test("fullscreen shows the 3D view alone, and leaving it brings the page back", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1200, height: 800 });
  try {
    await waitFirstJob(page);
    await drawn(page);
    const before = await layoutOf(page);
    await page.mouse.click(...center(before.fullscreenButton));
    await waitFor(page, (s) => s.fullscreen, "fullscreen", 10000);
    await page.waitForFunction(() => window.threedflow.layout().view.w >= 1190 && window.threedflow.layout().view.h >= 790);
    await page.screenshot({ path: path.join(out, "fullscreen.png") });
    const full = await layoutOf(page);
    await page.mouse.click(...center(full.fullscreenButton));
    await waitFor(page, (s) => !s.fullscreen, "leaving fullscreen", 10000);
  } finally { await browser.close(); }
});

if (fs.existsSync(path.join(sharedData, "blender_polymodel_mug.zip"))) {
  await test("polygon modelling: every edit of the mug shows in After (tint, outline), wireframe on", async () => {
    const { browser, page } = await open(WEBGL, "?renderer=webgl&url=shared-data/blender_polymodel_mug.zip");
    try {
      const s = await waitFirstJob(page, ["ready"], 120000);
      await drawn(page);
      const view = rectOf((await layoutOf(page)).view);
      await page.evaluate(() => window.threedflow.set({ legend: false }));
      const n = s.levels;
      let checked = 0;
      const unseen = [];
      for (let step = 1; step < n; step++) {
        const on = await afterDraw(page, () => page.evaluate((st) => window.threedflow.select(window.threedflow.status().levels, st), step));
        if (on.stepAdded === 0 && on.stepDeleted === 0) continue; // the edit that changed nothing
        // An outline, unless the edit replaced every face (a move of the whole mesh has no
        // boundary; its tint shows it).
        assert(on.edgeSegments > 0 || on.stepAdded === on.faces, `step ${step + 1}: an outline is drawn: ${JSON.stringify(on)}`);
        // Framed on the step's mesh (the session moves the whole mug at one point).
        const f0 = on.framed;
        await page.evaluate(() => window.threedflow.frame());
        await waitFor(page, (s) => s.framed > f0, "the frame", 10000);
        await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
        const a = PNG.sync.read(await page.screenshot());
        await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ highlight: false })));
        const b = PNG.sync.read(await page.screenshot());
        await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ highlight: true })));
        const frac = diffFraction(a, b, view);
        // An edit entirely on the far side of the model is not in sight from the first view.
        if (frac <= 0.0001) unseen.push(`${step + 1} (${on.stepAdded} added, ${on.stepDeleted} deleted)`);
        checked++;
      }
      assert(checked >= 15, `steps checked: ${checked}`);
      assert(unseen.length <= 2, `edits that show nothing in After: ${unseen.join(", ")}`);
      if (unseen.length) console.log(`     not in sight from the first view: steps ${unseen.join(", ")}`);
      const w = await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ wireframe: true })));
      assert(w.wireframe && w.edgeSegments > 1000, `wireframe edges: ${w.edgeSegments}`);
      await page.screenshot({ path: path.join(out, "mug-wireframe.png") });
      console.log(`     ${checked - unseen.length} of ${checked} edits changed the view; wireframe draws ${w.edgeSegments} segments`);
    } finally { await browser.close(); }
  });
} else {
  console.log(`skip polygon modelling: the mug (no ${path.join(sharedData, "blender_polymodel_mug.zip")}; set SHARED_DATA)`);
}

await test("works under a sub-path, and offline after the first visit", async () => {
  const browser = await chromium.launch({ executablePath: exe, args: WEBGL, headless: true });
  try {
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 } });
    const page = await context.newPage();
    await page.goto(`${origin}/sub/path/?renderer=webgl`);
    await waitFirstJob(page);
    await page.evaluate(() => navigator.serviceWorker.ready.then(() => new Promise((r) => setTimeout(r, 1500))));
    await context.setOffline(true);
    await page.reload();
    const s = await waitFirstJob(page, ["ready"], 60000);
    assert(s.snapshots === 25, `offline reload shows the demo: ${JSON.stringify(s)}`);
    await page.screenshot({ path: path.join(out, "offline.png") });
  } finally { await browser.close(); }
});

// Sharing: deep links, the .3dflow bundle, a step as GLB, the embed code and the example
// host page (issue: share a workflow).
async function shareItem(page, name) {
  const l = await layoutOf(page);
  assert(l.shareButton, `no Share menu: ${Object.keys(l)}`);
  if (!l[name]) await page.mouse.click(...center(l.shareButton));
  // The row shows from the frame after the click: on a loaded machine frames take seconds.
  for (let i = 0; i < 300; i++) {
    const r = (await layoutOf(page))[name];
    if (r) return r;
    await page.waitForTimeout(100);
  }
  throw new Error(`the Share menu has no ${name}`);
}
const BUNDLE_MAGIC = Buffer.from("3DFLOW\x00\x1a", "latin1");

await test("deep link: the address keeps the view; back and forward walk the steps; a copied address opens the same view", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 3)));
    await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ show: "change", wireframe: true, highlight: "multi" })));
    // Orbit with the mouse: the camera goes into the address too.
    const v = (await layoutOf(page)).view;
    await page.mouse.move(v.x + v.w / 2, v.y + v.h / 2);
    await page.mouse.down();
    await page.mouse.move(v.x + v.w / 2 + 120, v.y + v.h / 2 + 40, { steps: 6 });
    await page.mouse.up();
    const s = await waitFor(page, (s) => s.link.includes("level=8&step=3") && s.link.includes("show=change")
      && s.link.includes("wireframe=1") && s.link.includes("highlight=multi") && linkHasCamera(s), "the link", 20000);
    const hash = await waitForHash(page, s.link);
    console.log(`     address: #${hash}`);
    // A new step is a new history entry; back and forward walk them.
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 5)));
    await waitFor(page, (s) => s.link.includes("step=5"), "step 5 in the link", 20000);
    await waitForHash(page, null, (h) => h.includes("step=5"));
    await page.goBack();
    const back = await waitFor(page, (s) => s.level === 8 && s.step === 3, "back to step 3", 20000);
    assert(back.show === "change" && back.wireframe, `back keeps the display: ${JSON.stringify(back)}`);
    await page.goForward();
    await waitFor(page, (s) => s.level === 8 && s.step === 5, "forward to step 5", 20000);
    // Playing through the steps does not fill the history: Back after it goes to the
    // step before the playback.
    const entries = await page.evaluate(() => history.length);
    await page.keyboard.press("Home");
    await waitFor(page, (s) => s.step === 0, "Home", 20000);
    await page.keyboard.press("Space");
    await waitFor(page, (s) => s.step >= 3, "playback", 60000);
    await page.keyboard.press("Space");
    // Once stopped, the address settles at the step shown (the current entry is updated
    // at most every 300 ms): the entries are counted then.
    for (let i = 0; ; i++) {
      const a = await status(page);
      await page.waitForTimeout(400);
      const b = await status(page);
      const h = (await page.evaluate(() => location.hash)).replace(/^#/, "");
      if (a.step === b.step && new RegExp(`(^|&)step=${b.step}(&|$)`).test(h)) break;
      assert(i < 50, `the address never settled after the playback: ${h}`);
    }
    const after = await page.evaluate(() => history.length);
    assert(after <= entries + 1, `playback added ${after - entries} history entries`);
    // A step picked after it is a new entry again.
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(8, 1)));
    await waitForHash(page, null, (h) => /(^|&)step=1(&|$)/.test(h));
    const picked = await page.evaluate(() => history.length);
    assert(picked === after + 1, `a step picked after the playback added ${picked - after} entries`);
    // The copied address in another browser opens the same view.
    const second = await open(WEBGL, `?renderer=webgl#${hash}`);
    try {
      await waitFirstJob(second.page);
      const o = await waitFor(second.page, (t) => t.level === 8 && t.step === 3 && t.drawnVersion === t.meshVersion
        && Math.abs(t.camera.yaw - s.camera.yaw) < 1e-3, "the linked view", 30000);
      assert(o.show === "change" && o.wireframe && o.highlight === "multi", `the display: ${JSON.stringify(o)}`);
      for (const k of ["pitch", "distance"]) {
        assert(Math.abs(o.camera[k] - s.camera[k]) < 1e-3, `camera.${k}: ${o.camera[k]} vs ${s.camera[k]}`);
      }
      for (let k = 0; k < 3; k++) assert(Math.abs(o.camera.target[k] - s.camera.target[k]) < 1e-3, "camera target");
      await afterDraw(second.page, () => second.page.evaluate(() => window.threedflow.set({ before: false })));
      await second.page.screenshot({ path: path.join(out, "deep-link.png") });
      // A damaged fragment keeps what it can and says the rest in the console.
    } finally { await second.browser.close(); }
    const third = await open(WEBGL, `?renderer=webgl#level=4&step=9&show=sideways`);
    try {
      const t = await waitFirstJob(third.page);
      const o = await waitFor(third.page, (t) => t.level === 4, "level 4 from a damaged link", 30000);
      assert(o.step === 3 && o.show === "after", `the step is clamped, an unknown show ignored: ${JSON.stringify(o)}`);
      assert(third.logs.some((l) => l.includes("show=sideways")), `the console names it: ${third.logs.join(" | ")}`);
    } finally { await third.browser.close(); }
  } finally { await browser.close(); }
});

// The address is written at most every 300 ms, so right after a drag its camera may
// be one from the middle of the drag: wait for the one on screen.
function linkHasCamera(s) {
  const m = /(?:^|&)cam=([^&]*)/.exec(s.link);
  if (!m) return false;
  const v = m[1].split(",").map(Number);
  const c = s.camera;
  const want = [c.yaw, c.pitch, c.distance, ...c.target];
  return v.length === 6 && v.every((x, i) => Math.abs(x - want[i]) < 1e-3);
}

async function waitForHash(page, want, pred = null) {
  for (let i = 0; i < 100; i++) {
    const h = (await page.evaluate(() => location.hash)).replace(/^#/, "");
    if (pred ? pred(h) : h === want) return h;
    await page.waitForTimeout(100);
  }
  throw new Error(`the address never showed ${want}`);
}

await test("bundle: Save .3dflow downloads a small file that opens at once, at its view, and can be summarized again", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(6, 2)));
    await waitFor(page, (s) => s.link.includes("level=6&step=2"), "the link", 20000);
    const summary = await download(page, async () => page.mouse.click(...center(await scrollToControl(page, "exportButton"))));
    const item = await shareItem(page, "saveBundle");
    const b = await download(page, () => page.mouse.click(...center(item)));
    const zipSize = fs.statSync(path.join(dist, "static/demo.zip")).size;
    assert(b.name === "demo.3dflow" && b.bytes.subarray(0, 8).equals(BUNDLE_MAGIC), `the bundle: ${b.name}`);
    assert(b.bytes.length <= 0.3 * zipSize, `the bundle is ${b.bytes.length} bytes, the zip ${zipSize}`);
    console.log(`     ${b.name}: ${b.bytes.length} bytes (${(100 * b.bytes.length / zipSize).toFixed(1)} % of the zip)`);
    fixtures.set("/fixtures/saved.3dflow", b.bytes);
    // Dropped on a fresh page: no reading, no summarizing; the same summary, at its view.
    const second = await open(WEBGL, "?renderer=webgl");
    try {
      await waitFirstJob(second.page);
      const t0 = Date.now();
      const s = await afterJob(second.page, () => dropFiles(second.page, [{ name: "demo.3dflow", url: "/fixtures/saved.3dflow" }]));
      const ms = Date.now() - t0;
      assert(s.fromBundle && s.snapshots === 25 && s.levels === 25, `opened from the bundle: ${JSON.stringify(s)}`);
      const at = await waitFor(second.page, (t) => t.level === 6 && t.step === 2, "the bundle's view", 20000);
      assert(at.workerSummarizeSeconds === 0, `nothing was summarized: ${at.workerSummarizeSeconds}`);
      console.log(`     dropped bundle ready in ${ms} ms (read ${at.workerReadSeconds} s)`);
      const again = await download(second.page, async () => second.page.mouse.click(...center(await scrollToControl(second.page, "exportButton"))));
      assert(again.bytes.equals(summary.bytes), "the bundle's summary.json is the one it was saved with");
      // Other weights summarize again from the bundle.
      const w = await afterJob(second.page, () => second.page.evaluate(() => window.threedflow.set({ cost: "localized" })));
      assert(w.cost === "localized" && w.levels === 25 && w.workerSummarizeSeconds >= 0, `re-summarized: ${JSON.stringify(w)}`);
      // And by ?url=.
      const third = await open(WEBGL, "?renderer=webgl&url=/fixtures/saved.3dflow");
      try {
        const u = await waitFirstJob(third.page);
        assert(u.fromBundle && u.levels === 25, `?url= opens a bundle: ${JSON.stringify(u)}`);
        await waitFor(third.page, (t) => t.level === 6 && t.step === 2 && t.drawnVersion === t.meshVersion, "the view", 20000);
        await third.page.screenshot({ path: path.join(out, "bundle-url.png") });
      } finally { await third.browser.close(); }
    } finally { await second.browser.close(); }
  } finally { await browser.close(); }
});

await test("bundle: a truncated, newer or inconsistent .3dflow says what is wrong, and the page stays usable", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    const good = fs.readFileSync(path.join(dist, "static/demo.3dflow"));
    const newer = Buffer.from(good); newer.writeUInt32LE(7, 8);
    const hlen = good.readUInt32LE(12);
    const header = good.subarray(16, 16 + hlen).toString("latin1");
    const m = header.match(/"faces":(\d+)/);
    const wrong = String(Number(m[1]) + 1).padStart(m[1].length, "0").slice(-m[1].length);
    const counts = Buffer.concat([good.subarray(0, 16), Buffer.from(header.replace(m[0], `"faces":${wrong}`), "latin1"), good.subarray(16 + hlen)]);
    for (const [name, bytes, want] of [
      ["cut.3dflow", good.subarray(0, Math.floor(good.length / 2)), /cut\.3dflow.*damaged or incomplete/],
      ["newer.3dflow", newer, /newer\.3dflow.*newer 3DFlow.*version 7/],
      ["counts.3dflow", counts, /counts\.3dflow.*damaged or incomplete/],
    ]) {
      fixtures.set(`/fixtures/${name}`, bytes);
      const s = await afterJob(page, () => dropFiles(page, [{ name, url: `/fixtures/${name}` }]), ["error"], 30000);
      assert(want.test(s.error), `${name}: ${s.error}`);
      assert(s.snapshots === 25 && s.levels === 25, `${name}: the demo stays on screen`);
      console.log(`     ${s.error}`);
    }
    await page.screenshot({ path: path.join(out, "bundle-bad.png") });
    const ok = await afterJob(page, () => dropFiles(page, [{ name: "demo.3dflow", url: "/static/demo.3dflow" }]));
    assert(ok.fromBundle && ok.error === null, `a good bundle opens after the bad ones: ${JSON.stringify(ok)}`);
  } finally { await browser.close(); }
});

await test("export step: the selected step's mesh as GLB with the highlight as vertex colours", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    const s = await afterDraw(page, () => page.evaluate(() => window.threedflow.select(5, 2)));
    const item = await shareItem(page, "exportStep");
    const g = await download(page, () => page.mouse.click(...center(item)));
    assert(g.name === "demo-level5-step3.glb", g.name);
    assert(g.bytes.subarray(0, 4).toString() === "glTF" && g.bytes.readUInt32LE(4) === 2 && g.bytes.readUInt32LE(8) === g.bytes.length,
      `a GLB header: ${g.bytes.subarray(0, 12).toString("hex")}`);
    const jlen = g.bytes.readUInt32LE(12);
    const doc = JSON.parse(g.bytes.subarray(20, 20 + jlen).toString());
    const prim = doc.meshes[0].primitives[0];
    assert(prim.attributes.COLOR_0 !== undefined && prim.attributes.POSITION !== undefined, JSON.stringify(prim));
    const tris = doc.accessors[prim.indices].count / 3;
    assert(tris >= s.faces, `every face of the step: ${tris} triangles for ${s.faces} faces`);
    console.log(`     ${g.name}: ${g.bytes.length} bytes, ${tris} triangles, ${doc.accessors[prim.attributes.POSITION].count} vertices`);
  } finally { await browser.close(); }
});

await test("video: Record video plays the level step by step and downloads a WebM of it; Cancel discards one", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(4, 2)));
    const item = await shareItem(page, "recordVideo");
    const seen = new Set();
    // Polled while it records: the steps it plays, and the notice once it ends.
    const watch = (async () => {
      for (let i = 0; i < 2400; i++) {
        const s = await status(page);
        if (s.recording !== null) seen.add(s.step);
        if (s.recording === null && seen.size) return s;
        await page.waitForTimeout(50);
      }
      return null;
    })().catch(() => null);
    // Five holds of 0.6 s, or longer where frames are slow (a step waits to be drawn).
    const v = await download(page, () => page.mouse.click(...center(item)), 120000);
    const ended = await watch;
    assert(v.name === "demo-level4.webm", v.name);
    assert(v.bytes.subarray(0, 4).toString("hex") === "1a45dfa3" && v.bytes.includes(Buffer.from("webm")), "a WebM (EBML) file");
    assert(seen.has(0) && seen.has(3), `the recording played the level from its first step to its last: ${[...seen]}`);
    // Its length, as a video element reads it: the file says it (every frame carries the
    // clip's own time, so a loaded machine gives the same video); and what it shows, a
    // frame of each step decoded at its time, as a player would.
    const seen_ = await page.evaluate(async (b64) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const el = document.createElement("video");
      el.muted = true;
      // On the page (a player shows it): a seek then presents its frame, and says so.
      el.style.cssText = "position:fixed;left:0;top:0;width:64px;height:36px";
      document.body.appendChild(el);
      el.src = URL.createObjectURL(new Blob([bytes], { type: "video/webm" }));
      await new Promise((r, e) => { el.onloadedmetadata = r; el.onerror = () => e(new Error("the video does not load")); });
      const c = document.createElement("canvas");
      c.width = 64; c.height = 36;
      const g = c.getContext("2d", { willReadFrequently: true });
      const frames = [];
      for (const t of [0.3, 0.9, 1.5, 2.7]) {
        const shown = new Promise((r) => el.requestVideoFrameCallback((_, m) => r(m.mediaTime)));
        el.currentTime = t;
        const media = await Promise.race([shown, new Promise((r) => setTimeout(() => r(null), 10000))]);
        g.drawImage(el, 0, 0, c.width, c.height);
        const px = g.getImageData(0, 0, c.width, c.height).data;
        let sum = 0, lo = 255, hi = 0;
        for (let i = 0; i < px.length; i += 4) { const v = px[i] + px[i + 1] + px[i + 2]; sum = (sum * 31 + v) % 1000000007; lo = Math.min(lo, v / 3); hi = Math.max(hi, v / 3); }
        frames.push({ t, media, sum, range: hi - lo });
      }
      el.remove();
      return { duration: el.duration, width: el.videoWidth, height: el.videoHeight, frames };
    }, v.bytes.toString("base64"));
    const secs = seen_.duration;
    assert(Math.abs(secs - 3.0) < 0.05, `the video lasts ${secs} s: 4 steps held 0.6 s each, and the last once more (3 s)`);
    assert(seen_.width >= 100 && seen_.height >= 60 && seen_.width % 2 === 0 && seen_.height % 2 === 0, `size ${seen_.width} × ${seen_.height}`);
    assert(seen_.frames.map((f) => f.media).join() === "0,0.6,1.2,1.8", `each time shows its step's frame (0, 0.6, 1.2 and 1.8 s): ${JSON.stringify(seen_.frames)}`);
    assert(seen_.frames.every((f) => f.range > 20), `every step decodes to a picture: ${JSON.stringify(seen_.frames)}`);
    assert(new Set(seen_.frames.map((f) => f.sum)).size === 4, `each step's time shows its own picture: ${JSON.stringify(seen_.frames)}`);
    const notice = ended && ended.notice;
    assert(/^saved demo-level4\.webm \((VP8|VP9), 3\.0 s, 4 frames\)$/.test(notice), `notice when it ended: ${notice}`);
    console.log(`     ${v.name}: ${v.bytes.length} bytes, ${secs.toFixed(2)} s, ${seen_.width} × ${seen_.height}, steps ${[...seen].sort()}; ${notice}`);
    // Cancel stops a recording and saves nothing (a long one, whatever the machine: the
    // turntable at 30 frames a second, 5 holds of 1.2 s, 180 frames).
    await chooseInShareRow(page, "hold1200", (s) => s.clip.holdMs === 1200, "the hold chosen");
    await chooseInShareRow(page, "turntable", (s) => s.clip.turntable, "the turntable on");
    const again = await shareItem(page, "recordVideo");
    await page.mouse.click(...center(again));
    await waitFor(page, (s) => s.recording !== null, "recording", 10000);
    let c = null;
    for (let i = 0; i < 100 && !c; i++) { c = (await layoutOf(page)).cancelButton; if (!c) await page.waitForTimeout(50); }
    assert(c, "a Cancel button while recording");
    await page.mouse.click(...center(c));
    const s = await waitFor(page, (s) => s.recording === null, "cancelled", 10000);
    assert(s.notice === "video cancelled", `notice: ${s.notice}`);
  } finally { await browser.close(); }
});

// Clicks a choice of the Share row until the page shows it taken (a click in the very
// frame the row appears may land before egui knows the control).
async function chooseInShareRow(page, name, taken, what) {
  for (let i = 0; i < 4; i++) {
    if (taken(await status(page))) return;
    await page.mouse.click(...center(await shareItem(page, name)));
    try { return await waitFor(page, taken, what, 8000); } catch (e) { if (i === 3) throw e; }
  }
}

// A GIF's logical size and its frames' delays (hundredths), read block by block.
function readGif(b) {
  if (b.subarray(0, 6).toString("latin1") !== "GIF89a") throw new Error("not a GIF89a file");
  const width = b.readUInt16LE(6), height = b.readUInt16LE(8);
  let i = 13;
  if (b[10] & 0x80) i += 3 << ((b[10] & 7) + 1);
  const skipBlocks = () => { while (b[i] !== 0) i += b[i] + 1; i += 1; };
  const frames = [];
  let delay = 0, loops = false;
  while (i < b.length) {
    const t = b[i++];
    if (t === 0x3b) return { width, height, frames, loops, complete: true };
    if (t === 0x21) {
      const label = b[i++];
      if (label === 0xf9) delay = b.readUInt16LE(i + 2);
      if (label === 0xff && b.subarray(i + 1, i + 12).toString("latin1") === "NETSCAPE2.0") loops = true;
      skipBlocks();
    } else if (t === 0x2c) {
      const w = b.readUInt16LE(i + 4), h = b.readUInt16LE(i + 6), flags = b[i + 8];
      i += 9;
      if (flags & 0x80) i += 3 << ((flags & 7) + 1);
      i += 1; // LZW minimum code size
      skipBlocks();
      frames.push({ w, h, delay, palette: !!(flags & 0x80) });
    } else throw new Error(`a GIF block of type ${t} at ${i - 1}`);
  }
  return { width, height, frames, loops, complete: false };
}

await test("GIF: Export GIF makes a looping GIF of the level at the chosen width and hold, turning with the turntable; Cancel drops one", async () => {
  const { browser, page } = await open(WEBGL, "?renderer=webgl");
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(4, 2)));
    await chooseInShareRow(page, "gifWidth320", (s) => s.clip.gifWidth === 320, "the width chosen");
    await page.screenshot({ path: path.join(out, "share-row.png") });
    const seen = new Set();
    // The view as laid out while the GIF was made (the first poll may still see the
    // frame before the capture's layout: the share row open).
    const views = [];
    const watch = (async () => {
      for (let i = 0; i < 2400; i++) {
        const s = await status(page);
        if (s.gif !== null) {
          seen.add(s.step);
          views.push((await layoutOf(page)).view);
        }
        if (s.gif === null && seen.size) return;
        await page.waitForTimeout(50);
      }
    })();
    const g = await download(page, async () => page.mouse.click(...center(await shareItem(page, "exportGif"))), 120000);
    await watch;
    const gif = readGif(g.bytes);
    assert(g.name === "demo-level4.gif" && gif.complete && gif.loops, `${g.name}: ${JSON.stringify(gif)}`);
    const fits = (v) => Math.abs(gif.height - 320 * v.h / v.w) <= 2;
    assert(gif.width === 320 && views.some(fits), `320 wide, the view's aspect: ${gif.width} × ${gif.height} for views ${views.map((v) => `${v.w} × ${v.h}`).join(", ")}`);
    assert(JSON.stringify(gif.frames.map((f) => f.delay)) === "[60,60,60,120]", `a frame a step, 0.6 s each, the last twice: ${JSON.stringify(gif.frames)}`);
    assert(gif.frames.every((f) => f.palette && f.w === 320), "each frame has its own palette");
    assert(seen.has(0) && seen.has(3), `the GIF went through the level: ${[...seen]}`);
    const after = await waitFor(page, (s) => s.gif === null && s.notice && s.notice.startsWith("saved demo-level4.gif"), "the notice", 10000);
    console.log(`     ${g.name}: ${g.bytes.length} bytes, ${gif.width} × ${gif.height}, delays ${gif.frames.map((f) => f.delay)}; ${after.notice}`);
    // The turntable, a step held 0.3 s, at level 2: 3 holds of 0.3 s at 10 frames a
    // second, the camera back where it was at the end.
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(2, 0)));
    await chooseInShareRow(page, "hold300", (s) => s.clip.holdMs === 300, "the hold chosen");
    await chooseInShareRow(page, "turntable", (s) => s.clip.turntable, "the turntable on");
    const yaw = (await status(page)).camera.yaw;
    const yaws = new Set();
    const watchTurn = (async () => {
      for (let i = 0; i < 2400; i++) {
        const s = await status(page);
        if (s.gif !== null) yaws.add(s.camera.yaw.toFixed(2));
        if (s.gif === null && yaws.size) return;
        await page.waitForTimeout(50);
      }
    })();
    const t = await download(page, async () => page.mouse.click(...center(await shareItem(page, "exportGif"))), 120000);
    await watchTurn;
    const turn = readGif(t.bytes);
    assert(t.name === "demo-level2.gif" && turn.frames.length === 9 && turn.frames.every((f) => f.delay === 10),
      `9 frames of 0.1 s: ${JSON.stringify(turn.frames)}`);
    assert(yaws.size >= 3, `the camera turned while the GIF was made: ${[...yaws]}`);
    const back = await status(page);
    assert(Math.abs(back.camera.yaw - yaw) < 1e-4, `the camera is put back: ${back.camera.yaw} vs ${yaw}`);
    console.log(`     ${t.name}: ${t.bytes.length} bytes, ${turn.frames.length} frames, yaws seen ${[...yaws].join(" ")}`);
    // Cancel drops a GIF in the making; the page stays where it was.
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(10, 0)));
    await page.mouse.click(...center(await shareItem(page, "exportGif")));
    await waitFor(page, (s) => s.gif !== null, "making the GIF", 20000);
    let c = null;
    for (let i = 0; i < 100 && !c; i++) { c = (await layoutOf(page)).cancelButton; if (!c) await page.waitForTimeout(50); }
    assert(c, "a Cancel button while the GIF is made");
    await page.mouse.click(...center(c));
    const s = await waitFor(page, (s) => s.gif === null, "cancelled", 20000);
    assert(s.notice === "GIF cancelled" && Math.abs(s.camera.yaw - yaw) < 1e-4, `notice: ${s.notice}, yaw ${s.camera.yaw}`);
  } finally { await browser.close(); }
});

await test("embed: the embed code opens at the view; the example host page shows two summaries", async () => {
  const { browser, page } = await open(WEBGL, `?renderer=webgl&url=${encodeURIComponent("static/demo.zip")}`);
  try {
    await waitFirstJob(page);
    await drawn(page);
    await afterDraw(page, () => page.evaluate(() => window.threedflow.select(10, 4)));
    await waitFor(page, (s) => s.link.includes("level=10&step=4"), "the link", 20000);
    const item = await shareItem(page, "copyEmbed");
    await page.mouse.click(...center(item));
    await waitFor(page, (s) => s.notice && s.notice.startsWith("embed code copied"), "the notice", 10000);
    const code = await page.evaluate(() => window.threedflow.embedCode());
    assert(code.startsWith("<iframe ") && code.includes(`${origin}/?url=${origin}/static/demo.zip&amp;embed=1#level=10&amp;step=4`),
      `the embed code: ${code}`);
    console.log(`     ${code.slice(0, 140)}…`);
    // The snippet's address, opened as an iframe would.
    const src = code.match(/src="([^"]+)"/)[1].replace(/&amp;/g, "&");
    const e = await open(WEBGL, src.slice(origin.length + 1), { width: 800, height: 600 });
    try {
      await waitFirstJob(e.page);
      const o = await waitFor(e.page, (t) => t.level === 10 && t.step === 4, "the embedded view", 30000);
      assert(o.sidePanel === false, "embed mode");
    } finally { await e.browser.close(); }
  } finally { await browser.close(); }
  const h = await open(WEBGL, "static/embed-example.html", { width: 1000, height: 1800 });
  try {
    const frames = async () => (await Promise.all(h.page.frames().filter((f) => f !== h.page.mainFrame()).map(async (f) => {
      try { return await f.evaluate(() => window.threedflow ? window.threedflow.status() : null); } catch { return null; }
    })));
    let seen = [];
    for (let i = 0; i < 600; i++) {
      seen = await frames();
      if (seen.length === 2 && seen.every((s) => s && s.state === "ready" && s.drawnVersion === s.meshVersion && s.meshVersion > 0)) break;
      await h.page.waitForTimeout(200);
    }
    assert(seen.length === 2 && seen.every((s) => s && s.state === "ready"), `two ready summaries: ${JSON.stringify(seen.map((s) => s && [s.state, s.level, s.step]))}`);
    const levels = seen.map((s) => `${s.level}/${s.step}/${s.fromBundle}`).sort();
    assert(levels.includes("6/3/true") && levels.includes("12/7/false"), `each at its own view: ${levels}`);
    await h.page.screenshot({ path: path.join(out, "embed-example.png"), fullPage: true });
  } finally { await h.browser.close(); }
});

if (process.env.PERF_BUNDLE) {
  await test("perf: bundle against zip, time to ready in the page", async () => {
    const dir = path.resolve(process.env.PERF_DIR);
    const names = fs.readdirSync(dir).filter((f) => f.endsWith(".zip") && fs.existsSync(path.join(dir, f.replace(/\.zip$/, ".3dflow"))));
    const { browser, page } = await open(WEBGL, "?renderer=webgl");
    try {
      await waitFirstJob(page);
      console.log("     session                                  zip ready (s)  bundle ready (s)  speed-up   worker: zip read+diff, summarize / bundle decode (s)");
      for (const n of names.sort()) {
        const time = async (file) => {
          let best = Infinity, worker = null;
          for (let r = 0; r < 2; r++) {
            const t0 = Date.now();
            await afterJob(page, () => page.evaluate((u) => window.threedflow.load(u), `/perf/${file}`), ["ready"], 600000);
            const s = await waitFor(page, (s) => s.drawnVersion === s.meshVersion && s.meshVersion > 0, "drawn", 120000);
            const t = (Date.now() - t0) / 1000;
            if (t < best) { best = t; worker = [s.workerReadSeconds, s.workerSummarizeSeconds]; }
          }
          return [best, worker];
        };
        const [tz, wz] = await time(n), [tb, wb] = await time(n.replace(/\.zip$/, ".3dflow"));
        console.log(`     ${n.padEnd(40)} ${tz.toFixed(2).padStart(13)} ${tb.toFixed(2).padStart(17)} ${(tz / tb).toFixed(1).padStart(8)}×   ${wz[0].toFixed(2)}, ${wz[1].toFixed(2)} / ${wb[0].toFixed(2)} (${((wz[0] + wz[1]) / wb[0]).toFixed(0)}×)`);
      }
    } finally { await browser.close(); }
  });
}

// A big session in the page (PERF_BIG=1 PERF_DIR=… PERF_FILE=x.zip; scripts/bench-big.sh):
// picked from disk through Open… (the worker reads the File where it lies) and by ?url=,
// each from a fresh browser: time to ready, the wasm memory of page and worker
// (status().memory), every Chromium process's resident and proportional memory at peak
// (sampled from /proc every 100 ms), and the page's long tasks.
// Every Chromium process: its pid and its kind (`--type=`: "gpu-process", "renderer",
// "utility", …; "browser" for the one without).
function chromiumProcesses() {
  const out = [];
  for (const pid of fs.readdirSync("/proc").filter((d) => /^\d+$/.test(d))) {
    try {
      if (!fs.readlinkSync(`/proc/${pid}/exe`).includes("chromium")) continue;
      const type = (/--type=([a-z-]+)/.exec(fs.readFileSync(`/proc/${pid}/cmdline`, "utf8")) || [, "browser"])[1];
      out.push({ pid, type });
    } catch (e) { /* gone meanwhile */ }
  }
  return out;
}
// The CPU seconds (user and system, clock ticks of 10 ms) a /proc stat file gives, and
// the name in it.
function statOf(path) {
  const stat = fs.readFileSync(path, "utf8");
  const f = stat.slice(stat.lastIndexOf(")") + 2).split(" ");
  return { name: stat.slice(stat.indexOf("(") + 1, stat.lastIndexOf(")")), cpu: (Number(f[11]) + Number(f[12])) / 100 };
}
function chromiumMemory() {
  let rss = 0, pss = 0, n = 0;
  for (const { pid } of chromiumProcesses()) {
    try {
      const roll = fs.readFileSync(`/proc/${pid}/smaps_rollup`, "utf8");
      rss += Number(/^Rss:\s+(\d+)/m.exec(roll)[1]) * 1024;
      pss += Number(/^Pss:\s+(\d+)/m.exec(roll)[1]) * 1024;
      n += 1;
    } catch (e) { /* gone meanwhile */ }
  }
  return { rss, pss, n };
}
// CPU seconds each kind of Chromium process has used (the browser, the GPU process, the
// renderers with their workers, utilities).
function chromiumCpu() {
  const out = {};
  for (const { pid, type } of chromiumProcesses()) {
    try {
      out[type] = (out[type] || 0) + statOf(`/proc/${pid}/stat`).cpu;
    } catch (e) { /* gone meanwhile */ }
  }
  return out;
}
// CPU seconds of the renderer processes' threads, by name and thread id (Linux keeps 15
// characters of a name: the page's main thread shows as "chromium", each worker as
// "DedicatedWorker", beside the compositor's and the thread pool's).
function rendererThreads() {
  const out = {};
  for (const { pid } of chromiumProcesses().filter((p) => p.type === "renderer")) {
    try {
      for (const tid of fs.readdirSync(`/proc/${pid}/task`)) {
        try {
          const { name, cpu } = statOf(`/proc/${pid}/task/${tid}/stat`);
          out[`${name}#${tid}`] = cpu;
        } catch (e) { /* gone meanwhile */ }
      }
    } catch (e) { /* gone meanwhile */ }
  }
  return out;
}
if (process.env.PERF_BIG && process.env.PERF_FILE) {
  await test("perf: a big session picked from disk and by ?url=", async () => {
    const file = path.join(path.resolve(process.env.PERF_DIR), process.env.PERF_FILE);
    const mib = (b) => `${(b / (1 << 20)).toFixed(0)} MiB`;
    for (const how of (process.env.PERF_HOW || "picked,url").split(",")) {
      // PERF_QUERY=marks=page: every highlight made on the page's thread (for comparison).
      // PERF_SIZE=600x400: another viewport (where the renderer draws on the CPU, a
      // frame's cost grows with its pixels).
      const [vw, vh] = (process.env.PERF_SIZE || "1200x800").split("x").map(Number);
      const { browser, page } = await open(WEBGL, `?renderer=webgl${process.env.PERF_QUERY ? `&${process.env.PERF_QUERY}` : ""}`, { width: vw, height: vh });
      try {
        await waitFirstJob(page);
        await drawn(page);
        // As a visitor who picks a file a few seconds after the demo shows: the worker
        // has started the next read's helpers (PERF_COLD=1: not waited for).
        if (!process.env.PERF_COLD) await waitFor(page, (st) => st.workerSpares >= 2, "the next read's helpers", 60000);
        const idle = chromiumMemory();
        const cpu0 = chromiumCpu();
        const threads0 = rendererThreads();
        const frames0 = (await status(page)).frames;
        // Long tasks, and when the page's state changed (to tell reading from the rest).
        await page.evaluate(() => {
          window.__long = [];
          window.__states = [];
          window.__frames = [];
          window.__stop = false;
          new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__long.push([e.startTime, e.duration]); }).observe({ type: "longtask" });
          let last = null, frames = null;
          const { meshVersion: mesh0, job: job0 } = window.threedflow.status();
          window.__drawnAt = null;
          // Settled by the animation frame that sees the load end: the bench waits on it
          // in one call, rather than asking the busy page for its status every 100 ms.
          window.__done = new Promise((r) => { window.__settle = r; });
          const tick = () => {
            const s = window.threedflow.status();
            if (s.job > job0 && s.state === "error") window.__settle("error");
            if (s.state !== last) { window.__states.push([performance.now(), s.state]); last = s.state; }
            if (s.frames !== frames) { window.__frames.push(performance.now()); frames = s.frames; }
            // The first animation frame that finds the new session's first step drawn.
            if (window.__drawnAt === null && s.meshVersion > mesh0 && s.drawnVersion === s.meshVersion) {
              window.__drawnAt = performance.now();
              window.__settle("drawn");
            }
            if (!window.__stop) requestAnimationFrame(tick);
          };
          requestAnimationFrame(tick);
        });
        let peak = { rss: 0, pss: 0, n: 0 };
        let sampling = true;
        const threadsSeen = {};
        // PERF_SAMPLE=0: no sampling of memory and threads while the page works (reading
        // every process's smaps_rollup every 100 ms costs the driver a fifth of a core,
        // which a 2-core machine takes from the page): for timing alone.
        const sampleMemory = process.env.PERF_SAMPLE !== "0";
        const sampler = (async () => {
          while (sampling && sampleMemory) {
            const m = chromiumMemory();
            if (m.rss > peak.rss) peak = { ...m, pss: Math.max(m.pss, peak.pss) };
            else peak.pss = Math.max(peak.pss, m.pss);
            // A helper's thread ends with its read: keep what it had used when last seen.
            Object.assign(threadsSeen, rendererThreads());
            await new Promise((r) => setTimeout(r, 100));
          }
        })();
        // PERF_PROFILE=1: a CPU profile of the page's thread from the session's arrival
        // (the state turns "summarizing") to the first step drawn.
        const arrival = process.env.PERF_PROFILE ? await page.context().newCDPSession(page) : null;
        let profiling = null;
        if (arrival) {
          await arrival.send("Profiler.enable");
          await arrival.send("Profiler.setSamplingInterval", { interval: 500 });
          // PERF_PROFILE=reading: from the pick instead (the worker's reading included).
          if (process.env.PERF_PROFILE === "reading") await arrival.send("Profiler.start");
          profiling = (async () => {
            while (sampling && process.env.PERF_PROFILE !== "reading") {
              if ((await status(page)).state === "summarizing") return arrival.send("Profiler.start");
              await new Promise((r) => setTimeout(r, 100));
            }
          })();
        }
        // "ready" is the new session's first step drawn: a mesh after the one on screen
        // (the job ends before a step the worker draws is back).
        let t0 = Date.now();
        const done = async () => {
          let timer;
          try {
            return await Promise.race([page.evaluate(() => window.__done),
              new Promise((_, no) => { timer = setTimeout(() => no(new Error("no load's end in 900 s")), 900000); })]);
          } finally { clearTimeout(timer); }
        };
        if (how === "picked") {
          const button = (await layoutOf(page)).openButton;
          // A click in a frame that is slow to come may be dropped: click until the
          // picker opens.
          for (let i = 0; ; i++) {
            const chooser = page.waitForEvent("filechooser", { timeout: 10000 });
            await page.mouse.click(...center(button));
            // PERF_CHOOSER_MS=1500: that long in the file chooser before the pick, as a
            // visitor takes (the click's frames drawn before the clock starts).
            try {
              const c = await chooser;
              if (process.env.PERF_CHOOSER_MS) await page.waitForTimeout(Number(process.env.PERF_CHOOSER_MS));
              await c.setFiles(file);
              t0 = Date.now();
              break;
            } catch (e) { if (i === 3) throw e; }
          }
          await done();
        } else {
          await page.evaluate((u) => window.threedflow.load(u), `/perf/${process.env.PERF_FILE}`);
          await done();
        }
        const t = (Date.now() - t0) / 1000;
        const s = await status(page);
        const cpu1 = chromiumCpu();
        const threads1 = Object.assign(threadsSeen, rendererThreads());
        sampling = false;
        await sampler;
        const [long, states, frameTimes, drawnAt, origin] = await page.evaluate(() => { window.__stop = true; return [window.__long, window.__states, window.__frames, window.__drawnAt, performance.timeOrigin]; });
        // The page's clock counts from `origin`, on the system's clock the bench's `t0` is
        // read from: the pick on the page's clock.
        const pickAt = t0 - origin;
        // Ready ends at the first animation frame that finds the step drawn (the page's
        // own moment), not when the bench hears of it (a round trip to a busy page): that
        // moment is printed beside it.
        const ready = drawnAt !== null ? (drawnAt - pickAt) / 1000 : t;
        // Until the summary arrived (the page's state leaves "loading" for "summarizing"),
        // and after. Where the worker keeps the session, the session and its summary
        // arrive together and the state goes from "loading" to "ready": the worker's
        // summary is then taken as done its read and summarizing after the pick (on the
        // page's clock), which is when the worker starts.
        // A task before the pick (the click's frame, which opens the chooser) is neither.
        const arrivedAt = (states.find(([, st]) => st === "summarizing") || [Infinity])[0];
        const summaryAt = Math.min(arrivedAt, pickAt + 1000 * (s.workerReadSeconds + s.workerSummarizeSeconds));
        const during = long.filter(([t]) => t >= pickAt && t < summaryAt).map(([, d]) => d);
        const after = long.filter(([t]) => t >= summaryAt).map(([, d]) => d);
        if (s.state === "error") console.log(`     ${how}: error after ${t.toFixed(1)} s: ${s.error}`);
        else console.log(`     ${how}: ready in ${ready.toFixed(2)} s (the bench heard of it at ${t.toFixed(2)} s; worker read ${s.workerReadSeconds.toFixed(2)} s with ${s.workerReaders} reading, ${s.workerWarmReaders} started ahead, summarize ${s.workerSummarizeSeconds.toFixed(2)} s; ${s.sessionOnPage !== false ? `the page decoded the session in ${s.decodeSlices} slices, ${s.decodeSeconds.toFixed(2)} s` : "the session stays in the worker, which draws the steps"}); ${s.snapshots} snapshots`);
        const wasm = s.memory ? `page ${mib(s.memory.page)}, worker ${mib(s.memory.worker)}` : "not reported";
        const chromium = sampleMemory ? `${peak.n} processes, RSS ${mib(peak.rss)}, PSS ${mib(peak.pss)}` : "not sampled (PERF_SAMPLE=0)";
        console.log(`       wasm memory: ${wasm}; Chromium at peak: ${chromium} (before opening: RSS ${mib(idle.rss)}, PSS ${mib(idle.pss)})`);
        const used = Object.keys(cpu1).map((k) => `${k} ${(cpu1[k] - (cpu0[k] || 0)).toFixed(1)} s`).join(", ");
        console.log(`       the page drew ${s.frames - frames0} frames (software renderer: ${s.software}); CPU time from opening to drawn: ${used}`);
        // The renderer's threads by name, summed (a thread that ended meanwhile counted
        // as last sampled, at most 100 ms before it ended).
        const byName = {};
        for (const k of Object.keys(threads1)) {
          const d = threads1[k] - (threads0[k] || 0);
          if (d >= 0.05) (byName[k.replace(/#\d+$/, "")] ||= []).push(d);
        }
        const sum = (l) => l.reduce((a, b) => a + b, 0);
        const named = Object.entries(byName).sort((a, b) => sum(b[1]) - sum(a[1]))
          .map(([k, each]) => `${k} ${sum(each).toFixed(1)} s${each.length > 1 ? ` (${each.length} threads: ${each.map((x) => x.toFixed(1)).join(", ")})` : ""}`);
        console.log(`       the renderer's threads from opening to drawn${sampleMemory ? "" : " (those that ended meanwhile, such as the helpers, are counted only when sampled)"}: ${named.join(", ")}`);
        const say = (l) => `${l.length}${l.length ? `, longest ${Math.max(...l).toFixed(0)} ms` : ""}`;
        const before = long.filter(([t]) => t < pickAt).map(([, d]) => d);
        console.log(`       main-thread long tasks (> 50 ms) while the worker read and summarized: ${say(during)}; after, building the levels and the first step: ${say(after)}${before.length ? `; before the pick: ${say(before)}` : ""} (pick@${(pickAt / 1000).toFixed(1)}s ${states.map(([t, st]) => `${st}@${(t / 1000).toFixed(1)}s`).join(" ")})`);
        if (process.env.PERF_LONG) {
          console.log(`       each long task (start s: ms): ${long.map(([t, d]) => `${(t / 1000).toFixed(2)}: ${d.toFixed(0)}`).join(", ")}`);
          console.log(`       each frame seen drawn (s): ${frameTimes.slice(1).map((t) => (t / 1000).toFixed(2)).join(", ")}`);
          // After the read: from the session's arrival (the state turns "summarizing")
          // to the first step seen drawn, both on the page's clock.
          if (drawnAt !== null && arrivedAt !== Infinity) console.log(`       from the session's arrival to its first step drawn: ${((drawnAt - arrivedAt) / 1000).toFixed(2)} s`);
        }
        if (arrival) {
          await profiling;
          const { profile } = await arrival.send("Profiler.stop");
          // PERF_PROFILE_OUT=FILE: the profile itself, for DevTools or a script.
          if (process.env.PERF_PROFILE_OUT) fs.writeFileSync(process.env.PERF_PROFILE_OUT, JSON.stringify(profile));
          console.log(`       the page's thread from ${process.env.PERF_PROFILE === "reading" ? "the pick" : "the session's arrival"} to the first step drawn, self time: ${topSelf(profile, 30)}`);
        }
        if (s.state === "error") continue;
        const by = (s) => s.sessionOnPage === false ? `the worker, which drew ${s.stepsFromWorker} steps (the last in ${(s.meshBuildMs / 1000).toFixed(2)} s)`
          : s.marksFromWorker > 0 ? `the worker (${s.marksFromWorker} steps, ${s.marksAhead} of them ahead, the last in ${s.marksSeconds.toFixed(2)} s)` : "the page";
        console.log(`       the first step's highlight made by ${by(s)}`);
        // Then the visitor picks the level's other steps, one after the other.
        const picks = [], longBefore = (await page.evaluate(() => window.__long.length));
        // PERF_PROFILE=1: a CPU profile of the page's thread while the steps are picked.
        const cdp = process.env.PERF_PROFILE ? await page.context().newCDPSession(page) : null;
        if (cdp) {
          await cdp.send("Profiler.enable");
          await cdp.send("Profiler.setSamplingInterval", { interval: 500 });
          await cdp.send("Profiler.start");
        }
        for (let k = 1; k <= 4; k++) {
          const tp = Date.now();
          const got = await afterDraw(page, () => page.evaluate((k) => window.threedflow.select(8, k), k), 300000);
          picks.push((Date.now() - tp) / 1000);
          assert(got.level === 8 && got.step === k && got.faces > 0, `step ${k} of level 8 drawn: ${JSON.stringify(got)}`);
        }
        const [pickLong, last] = await page.evaluate((n) => [window.__long.slice(n).map(([, d]) => d), window.threedflow.status()], longBefore);
        console.log(`       steps 2-5 of level 8 picked in turn: ${picks.map((p) => `${p.toFixed(2)} s`).join(", ")} to drawn; long tasks meanwhile: ${say(pickLong)}; highlights made by ${by(last)}; levels measured by the worker: ${last.qualityFromWorker}`);
        if (cdp) {
          console.log(`       the page's thread while picking, self time: ${topSelf((await cdp.send("Profiler.stop")).profile)}`);
        }
      } finally { await browser.close(); }
    }
  });
}

/** The functions a CPU profile (CDP's) spent most time in, by self time. */
function topSelf(profile, n = 15) {
  const self = new Map(), byId = new Map(profile.nodes.map((x) => [x.id, x]));
  profile.samples.forEach((id, i) => {
    const f = byId.get(id).callFrame.functionName || "(anonymous)";
    self.set(f, (self.get(f) || 0) + (profile.timeDeltas[i] || 0));
  });
  const top = [...self.entries()].filter(([f]) => f !== "(idle)" && f !== "(program)").sort((a, b) => b[1] - a[1]).slice(0, n);
  return top.map(([f, us]) => `${f.replace(/::h[0-9a-f]{16}$/, "").slice(0, 70)} ${(us / 1000).toFixed(0)} ms`).join("; ");
}

if (process.env.PERF) {
  await test("perf: what one frame of the page costs the GPU process", async () => {
    // The demo on screen, the pointer moved over the view once a second for 10 s (each
    // move redraws the page): the GPU process's CPU time per frame drawn. Where the
    // browser draws on the CPU (SwiftShader here) that is the frame's rasterizing.
    for (const [w, h] of [[1200, 800], [600, 400]]) {
      const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: w, height: h });
      try {
        await waitFirstJob(page);
        await drawn(page);
        await page.waitForTimeout(2000);
        const gpu = () => chromiumCpu()["gpu-process"] || 0;
        const renderer = () => chromiumCpu().renderer || 0;
        // PERF_PROFILE=1: a CPU profile of the page's thread over the frames.
        const cdp = process.env.PERF_PROFILE ? await page.context().newCDPSession(page) : null;
        if (cdp) {
          await cdp.send("Profiler.enable");
          await cdp.send("Profiler.setSamplingInterval", { interval: 200 });
          await cdp.send("Profiler.start");
        }
        const [f0, c0, r0] = [(await status(page)).frames, gpu(), renderer()];
        for (let i = 0; i < 10; i++) {
          await page.mouse.move(w * (0.3 + 0.02 * i), h * 0.35);
          await page.waitForTimeout(1000);
        }
        const [f1, c1, r1] = [(await status(page)).frames, gpu(), renderer()];
        if (cdp) console.log(`     the page's thread over those frames, self time: ${topSelf((await cdp.send("Profiler.stop")).profile, 25)}`);
        const s = await status(page);
        const n = Math.max(1, f1 - f0);
        console.log(`     ${w} × ${h} (${s.renderer}${s.software ? ", drawn on the CPU" : ""}): ${f1 - f0} frames in 10 s, the GPU process ${(c1 - c0).toFixed(2)} s of CPU: ${((c1 - c0) / n).toFixed(3)} s a frame; the page's process ${((r1 - r0) / n).toFixed(3)} s a frame`);
      } finally { await browser.close(); }
    }
  });

  await test("perf: frame times while summarizing and time to a new step", async () => {
    const { browser, page } = await open(WEBGPU, "");
    try {
      // Start from an idle page (the demo is shown), then open the session to measure.
      await waitFirstJob(page);
      await drawn(page);
      await page.evaluate(() => {
        window.__long = [];
        try { new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__long.push(e.duration); }).observe({ type: "longtask", buffered: false }); } catch (e) {}
      });
      const before = (await status(page)).job;
      const frames = await page.evaluate(([url, before]) => new Promise((resolve) => {
        window.threedflow.load(url);
        const times = []; let last = performance.now();
        function tick(t) {
          const s = window.threedflow && window.threedflow.status();
          if (s && s.job > before && (s.state === "loading" || s.state === "summarizing")) times.push(t - last);
          last = t;
          if (s && s.job > before + 1 && (s.state === "ready" || s.state === "error")) return resolve(times);
          requestAnimationFrame(tick);
        }
        requestAnimationFrame(tick);
      }), [process.env.PERF_URL, before]);
      const s = await status(page);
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
        const layout = await layoutOf(page);
        const row = layout.rows[Math.min(k, layout.rows.length - 1)];
        const st = await afterDraw(page, () => page.mouse.click(row.x + row.width * (0.15 + 0.13 * k), row.y + row.height / 2)).catch(() => null);
        if (st) times.push(`${st.selectToFrameMs?.toFixed(0)} (build ${st.meshBuildMs?.toFixed(0)}, ${st.faces} faces)`);
      }
      console.log(`     select → frame ms: ${times.join("; ")}`);
    } finally { await browser.close(); }
  });
}

// The viewer's tools on a big session (PERF_VIEW=1 PERF_DIR=… PERF_URL=/perf/…): the frame
// time of each highlight mode and tool while the camera turns, and a click's filter.
if (process.env.PERF_VIEW && process.env.PERF_URL) {
  await test("perf: frame time per display mode and a click's spatial filter", async () => {
    const { browser, page } = await open(WEBGL, "?renderer=webgl", { width: 1200, height: 800 });
    try {
      await waitFirstJob(page);
      const t0 = Date.now();
      await afterJob(page, () => page.evaluate((u) => window.threedflow.load(u), process.env.PERF_URL), ["ready"], 900000);
      const s0 = await drawn(page, 120000);
      console.log(`     ready in ${((Date.now() - t0) / 1000).toFixed(1)} s: ${s0.snapshots} snapshots, ${s0.faces} faces on screen`);
      await afterDraw(page, () => page.evaluate((n) => window.threedflow.select(n, Math.floor(n / 2)), s0.levels), 120000);
      await page.evaluate(() => window.threedflow.set({ legend: false }));
      const l = await layoutOf(page);
      const [cx, cy] = center(l.view).map(Math.round);
      // A frame: one small drag move, answered by two animation frames.
      const frameMs = async () => {
        await page.mouse.move(cx, cy);
        await page.mouse.down();
        const times = [];
        for (let i = 1; i <= 8; i++) {
          const t = Date.now();
          await page.mouse.move(cx + 6 * i, cy);
          await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
          times.push((Date.now() - t) / 2);
        }
        await page.mouse.up();
        times.sort((a, b) => a - b);
        return times[4];
      };
      const rows = [];
      // Each setting draws a new mesh, but the mirror's (the same mesh, seen twice).
      const modes = [
        ["off", { highlight: "off" }], ["gold", { highlight: "gold" }], ["gyw", { highlight: "gyw" }],
        ["multi", { highlight: "multi" }], ["signed", { highlight: "signed" }], ["matcap", { highlight: "matcap" }],
        ["wireframe", { highlight: "gold", wireframe: true }], ["mirror", { wireframe: false, mirror: true }],
        ["compare", { mirror: false, compare: true }], ["change only", { compare: false, show: "change" }],
      ];
      for (const [name, set] of modes) {
        const tb = Date.now();
        const apply = () => page.evaluate((x) => window.threedflow.set(x), set);
        const st = name === "mirror"
          ? await apply().then(() => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))))).then(() => status(page))
          : await afterDraw(page, apply, 120000);
        const build = Date.now() - tb;
        rows.push(`${name}: ${(await frameMs()).toFixed(0)} ms a frame (${st.faces} faces; the switch drawn in ${build} ms)`);
      }
      await afterDraw(page, () => page.evaluate(() => window.threedflow.set({ show: "after" })), 120000);
      console.log("     " + rows.join("\n     "));
      // A click on the model to the filtered view on screen, twice (the first builds the
      // index), each once the pointer is seen there (its hover ring drawn), as a visitor
      // clicks.
      for (const k of [1, 2]) {
        await page.mouse.move(cx + 20 * k, cy + 30);
        await waitFor(page, (s) => s.filter.hover !== null, "the hover ring", 60000);
        const tc = Date.now();
        const st = await afterDraw(page, () => page.mouse.click(cx + 20 * k, cy + 30), 120000);
        console.log(`     click ${k} → filtered view drawn: ${Date.now() - tc} ms (pick ${st.filter.pickMs?.toFixed(1)} ms, ${st.filter.faces} faces selected, ${st.filter.dimmedSteps} steps dimmed)`);
      }
      await page.screenshot({ path: path.join(out, "perf-view.png") });
    } finally { await browser.close(); }
  });
}

server.close();
fs.writeFileSync(path.join(out, "results.txt"), results.join("\n") + "\n");
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
