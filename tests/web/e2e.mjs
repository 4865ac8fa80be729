// End-to-end test of the browser build in headless Chromium (Debian's /usr/bin/chromium,
// driven by playwright-core): the page built by `sh web/build.sh` is served from a
// sub-path on localhost and used as a student would, by pointer, keys and files.
//
//   (cd tests/web && npm ci) && node --test tests/web/
//
// Environment: SHADELAB_WEB_DIR (default $CARGO_TARGET_DIR/web or target/web),
// SHADELAB_BIN (the native `shadelab`, for the byte-for-byte export check; default
// target/release/shadelab), CHROMIUM (default /usr/bin/chromium). Screenshots go to
// target/web-test/. The app reports its state in the `data-*` attributes of
// `#shadelab-state` (see src/app/web.rs); pixels are read from screenshots.

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import http from "node:http";
import path from "node:path";
import zlib from "node:zlib";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const targetDir = path.resolve(root, process.env.CARGO_TARGET_DIR ?? "target");
const site = path.resolve(process.env.SHADELAB_WEB_DIR ?? path.join(targetDir, "web"));
const nativeBin = path.resolve(process.env.SHADELAB_BIN ?? path.join(targetDir, "release", "shadelab"));
const shots = path.join(targetDir, "web-test");
// Served below a sub-path, as a course page would: every asset must be linked relatively.
const subPath = "/course/lighting/shadelab/";
const desktop = { width: 1400, height: 860 };

let server;
let browser;
let base;

before(async () => {
    assert.ok(fs.existsSync(path.join(site, "index.html")), `no page in ${site}: run sh web/build.sh`);
    fs.rmSync(shots, { recursive: true, force: true });
    fs.mkdirSync(shots, { recursive: true });
    server = http.createServer(serve);
    await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
    base = `http://127.0.0.1:${server.address().port}${subPath}`;
    browser = await chromium.launch({
        executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
        headless: true,
        args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
    });
});

after(async () => {
    await browser?.close();
    await new Promise((resolve) => (server ? server.close(resolve) : resolve()));
});

const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };

function serve(request, response) {
    const url = new URL(request.url, "http://localhost");
    const inside = url.pathname.startsWith(subPath) ? url.pathname.slice(subPath.length) : null;
    const file = inside === null ? null : path.join(site, inside === "" ? "index.html" : inside);
    if (!file || !file.startsWith(site) || !fs.existsSync(file) || fs.statSync(file).isDirectory()) {
        response.writeHead(404).end("not found");
        return;
    }
    response.writeHead(200, { "content-type": types[path.extname(file)] ?? "application/octet-stream" });
    fs.createReadStream(file).pipe(response);
}

// ---- the page -------------------------------------------------------------------------

async function open(hash = "", options = {}) {
    const context = await browser.newContext({ viewport: desktop, acceptDownloads: true, ...options });
    await context.grantPermissions(["clipboard-read", "clipboard-write"], { origin: new URL(base).origin });
    const page = await context.newPage();
    const problems = [];
    page.on("pageerror", (error) => problems.push(error.message));
    await page.goto(base + hash);
    await settled(page);
    page.problems = problems;
    return page;
}

async function state(page) {
    return page.$eval("#shadelab-state", (element) => ({ ...element.dataset }));
}

/** Waits until the app shows a full frame newer than generation `after`. */
async function settled(page, after = 0) {
    await page.waitForFunction((after) => {
        const s = document.getElementById("shadelab-state").dataset;
        if (s.status && s.status !== "loading" && s.status !== "running") return true;
        return s.generation !== undefined && s.generation !== "" && Number(s.generation) > after
            && s.preview === "false";
    }, after, { timeout: 60_000 });
    const s = await state(page);
    assert.equal(s.status, "running", `the app did not start: ${s.status}`);
    return s;
}

function targets(s) {
    const found = {};
    for (const entry of (s.targets ?? "").split(";").filter(Boolean)) {
        const [name, rect] = entry.split(":");
        const [x, y, w, h] = rect.split(",").map(Number);
        found[name] = { x, y, w, h, cx: x + w / 2, cy: y + h / 2 };
    }
    return found;
}

async function target(page, name) {
    const found = targets(await state(page))[name];
    assert.ok(found, `the app shows no ${name}`);
    return found;
}

async function click(page, name) {
    const t = await target(page, name);
    await page.mouse.click(t.cx, t.cy);
}

/** Clicks a menu, then an item in it. */
async function menu(page, name, item) {
    // The targets are those of the last frame drawn: a menu still open, or still listed
    // while it closes, would turn the click on its name into a close. Wait until the item
    // is gone, so the item found below is the one of the menu this click opens.
    await page.waitForFunction((item) =>
        !document.getElementById("shadelab-state").dataset.targets.includes(`${item}:`), item);
    await click(page, name);
    await page.waitForFunction((item) =>
        document.getElementById("shadelab-state").dataset.targets.includes(`${item}:`), item);
    await click(page, item);
}

/** Screenshot of the view (the first panel) as RGBA pixels, also saved as `name`.png. */
async function view(page, name) {
    const v = await target(page, "view");
    const png = await page.screenshot({ path: path.join(shots, `${name}.png`) });
    const image = decodePng(png);
    const scale = image.width / page.viewportSize().width;
    const [x0, y0] = [Math.ceil(v.x * scale), Math.ceil(v.y * scale)];
    const [w, h] = [Math.floor(v.w * scale), Math.floor(v.h * scale)];
    const data = new Uint8Array(w * h * 4);
    for (let y = 0; y < h; y++) {
        const row = ((y0 + y) * image.width + x0) * 4;
        data.set(image.data.subarray(row, row + w * 4), y * w * 4);
    }
    return { width: w, height: h, data, scale };
}

/** The pixels that differ from the view's top-left (background) colour; `inner` where the
 * pixels 3 px away on each side do too (not a line's, a label's or an edge's). */
function surface(v) {
    const bg = v.data.subarray(0, 3);
    const shown = (x, y) => {
        if (x < 0 || y < 0 || x >= v.width || y >= v.height) return false;
        const i = (y * v.width + x) * 4;
        return Math.abs(v.data[i] - bg[0]) + Math.abs(v.data[i + 1] - bg[1]) + Math.abs(v.data[i + 2] - bg[2]) > 40;
    };
    const pixels = [];
    for (let i = 0; i < v.width * v.height; i++) {
        const [x, y] = [i % v.width, Math.floor(i / v.width)];
        if (shown(x, y)) {
            const [r, g, b] = v.data.subarray(i * 4, i * 4 + 3);
            const inner = shown(x - 3, y) && shown(x + 3, y) && shown(x, y - 3) && shown(x, y + 3);
            pixels.push({ x, y, r, g, b, l: r + g + b, inner });
        }
    }
    return pixels;
}

/** Centre of the brightest 0.5 % of the surface's inner pixels (so not the overlays' light
 * anti-aliased fringes). */
function highlight(surface) {
    const pixels = surface.filter((p) => p.inner);
    const top = [...pixels].sort((a, b) => b.l - a.l).slice(0, Math.max(1, pixels.length / 200));
    return { x: mean(top.map((p) => p.x)), y: mean(top.map((p) => p.y)), l: top[0].l };
}

const mean = (values) => values.reduce((a, b) => a + b, 0) / values.length;

/** Among neighbouring lit gold pixels (left and right), the share that are the same colour:
 * high for flat shading (one colour per face), low for per-pixel shading. */
function sameAsNeighbour(v) {
    const lit = (i) => {
        const [r, g, b] = v.data.subarray(i * 4, i * 4 + 3);
        return r + g + b > 150 && r + g + b < 700 && r > b + 30;
    };
    let pairs = 0;
    let same = 0;
    for (let y = 0; y < v.height; y++) {
        for (let x = 0; x + 1 < v.width; x++) {
            const i = y * v.width + x;
            if (lit(i) && lit(i + 1)) {
                pairs++;
                if ([0, 1, 2].every((c) => v.data[i * 4 + c] === v.data[i * 4 + 4 + c])) same++;
            }
        }
    }
    assert.ok(pairs > 1000, `${pairs} lit pixel pairs`);
    return same / pairs;
}

/** Drags with the mouse from `from` by (dx, dy) in `steps`; returns the states seen between steps. */
async function drag(page, from, dx, dy, steps = 12) {
    const seen = [];
    await page.mouse.move(from.cx, from.cy);
    await page.mouse.down();
    for (let i = 1; i <= steps; i++) {
        await page.mouse.move(from.cx + (dx * i) / steps, from.cy + (dy * i) / steps);
        await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
        seen.push(await state(page));
    }
    await page.mouse.up();
    return seen;
}

// ---- the tests ------------------------------------------------------------------------

let defaultDocument;

test("the page loads from a sub-path and shows the lit gold sphere", async () => {
    const page = await open();
    const s = await state(page);
    defaultDocument = s.document;
    assert.match(s.document, /\[\[objects\]\]/);
    assert.equal(s.shading, "phong");
    assert.equal(s.error, "");
    const v = await view(page, "1-loaded");
    const sphere = surface(v);
    const share = sphere.length / (v.width * v.height);
    assert.ok(share > 0.08 && share < 0.7, `the sphere covers ${(share * 100).toFixed(1)} % of the view`);
    const lit = sphere.filter((p) => p.l > 150);
    assert.ok(lit.length > sphere.length / 10, "much of the sphere is lit");
    const [r, g, b] = ["r", "g", "b"].map((c) => mean(lit.map((p) => p[c])));
    assert.ok(r > g && g > b + 20, `lit pixels are gold, not ${[r, g, b].map(Math.round)}`);
    const spot = highlight(sphere);
    assert.ok(spot.l > 600, `a specular highlight (brightest ${spot.l})`);
    assert.ok(Math.min(...sphere.map((p) => p.l)) < 120, "a shaded side");
    console.log(`# time to first frame: ${s.firstFrameMs} ms (navigation start to the first full frame); ` +
        `render ${s.renderMs} ms, frame ${s.frameMs} ms, view ${v.width}x${v.height} px`);
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test("dragging the light moves the highlight; previews are drawn while dragging", async () => {
    const page = await open();
    const before = await state(page);
    const spotBefore = highlight(surface(await view(page, "2-before-drag")));
    const handle = await target(page, "light-2");
    const seen = await drag(page, handle, 320, 60);
    const afterDrag = await settled(page, Number(seen.at(-1).generation));
    const spotAfter = highlight(surface(await view(page, "2-after-drag")));
    const moved = Math.hypot(spotAfter.x - spotBefore.x, spotAfter.y - spotBefore.y);
    assert.ok(moved > 20, `the highlight moved ${moved.toFixed(1)} px`);
    assert.notEqual(afterDrag.document, before.document);
    const previews = seen.filter((s) => s.preview === "true");
    assert.ok(previews.length >= 3, `${previews.length} preview frames while dragging`);
    const ms = (list, key) => list.map((s) => Number(s[key])).filter((x) => x > 0);
    console.log(`# drag: ${previews.length}/${seen.length} steps showed half-resolution previews; ` +
        `preview render ${summary(ms(previews, "renderMs"))} ms, preview frame ${summary(ms(previews, "frameMs"))} ms; ` +
        `full frame after the drag: render ${afterDrag.renderMs} ms`);
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

function summary(values) {
    if (values.length === 0) return "n/a";
    const sorted = [...values].sort((a, b) => a - b);
    return `median ${sorted[Math.floor(sorted.length / 2)].toFixed(1)} (min ${sorted[0]}, max ${sorted.at(-1)})`;
}

test("keys switch the shading mode", async () => {
    const page = await open();
    const phong = sameAsNeighbour(await view(page, "3-phong"));
    assert.ok(phong < 0.3, `Phong shading varies from pixel to pixel (${phong.toFixed(2)} repeat)`);
    await page.focus("#shadelab-canvas");
    let s = await state(page);
    await page.keyboard.press("f");
    s = await settled(page, Number(s.generation));
    assert.equal(s.shading, "flat");
    const flat = sameAsNeighbour(await view(page, "3-flat"));
    assert.ok(flat > 0.6, `flat shading repeats one colour per face (${flat.toFixed(2)} repeat)`);
    await page.keyboard.press("t");
    s = await settled(page, Number(s.generation));
    assert.equal(s.shading, "toon");
    await view(page, "3-toon");
    await page.context().close();
});

let linked;

test("a copied scene link reopens the same scene", async () => {
    const page = await open();
    let s = await state(page);
    await page.focus("#shadelab-canvas");
    await page.keyboard.press("t");
    s = await settled(page, Number(s.generation));
    const handle = await target(page, "light-2");
    const seen = await drag(page, handle, -60, 120, 6);
    s = await settled(page, Number(seen.at(-1).generation));
    assert.notEqual(s.document, defaultDocument);
    await menu(page, "file", "copy-link");
    await page.waitForFunction(() => document.getElementById("shadelab-state").dataset.link !== "");
    s = await state(page);
    const copied = await page.evaluate(() => navigator.clipboard.readText());
    assert.equal(copied, s.link);
    assert.ok(copied.startsWith(base + "#scene="), copied);
    assert.equal(page.url(), copied, "the address bar shows the link too");
    await view(page, "4-original");

    const reopened = await open(copied.slice(base.length));
    const r = await state(reopened);
    assert.equal(r.document, s.document, "the same diagram text");
    assert.equal(r.shading, "toon");
    assert.equal(r.notice, "");
    // Its pixels: the downloads test renders this scene natively and compares bytes.
    await view(reopened, "4-reopened");
    linked = { hash: copied.slice(base.length), document: s.document };
    await page.context().close();
    await reopened.context().close();
});

test("bundled diagrams open by name, with their OBJ models", async () => {
    const page = await open("#diagram=gold-sphere-vectors");
    let s = await state(page);
    assert.match(s.document, /title = "Phong reflection: N, L, V, R, H at a point"/);
    assert.equal(s.error, "");
    assert.equal(s.notice, "");
    assert.equal(await page.title(), "gold-sphere-vectors — shadelab");
    await view(page, "5-gold-sphere-vectors");
    // A changed fragment while the page is open (no reload).
    await page.evaluate(() => { location.hash = "diagram=obj-soccer-ball"; });
    await page.waitForFunction(() => document.title.startsWith("obj-soccer-ball"));
    s = await settled(page, Number(s.generation));
    assert.equal(s.error, "", "the bundled OBJ model resolves");
    assert.match(s.document, /soccer_ball\.obj/);
    await view(page, "5-obj-soccer-ball");
    await page.context().close();
});

test("malformed links say what is wrong and open the default scene", async () => {
    assert.ok(linked, "needs the link of the previous test");
    const data = linked.hash.slice("#scene=".length);
    const broken = {
        truncated: [`#scene=${data.slice(0, Math.floor(data.length * 0.6))}`, /cut short/],
        damaged: [`#scene=${data.slice(0, 20)}${data[20] === "A" ? "B" : "A"}${data.slice(21)}`, /damaged/],
        "bad character": [`#scene=${data.slice(0, 10)}*${data.slice(10)}`, /`\*` at character 11/],
        unknown: ["#diagram=no-such-figure", /no bundled diagram named `no-such-figure`/],
    };
    for (const [name, [hash, message]] of Object.entries(broken)) {
        const page = await open(hash);
        const s = await state(page);
        assert.match(s.notice, message, name);
        assert.match(s.notice, /default scene is shown/);
        assert.equal(s.document, defaultDocument, `${name}: the default scene`);
        await view(page, `6-${name.replace(" ", "-")}`);
        assert.deepEqual(page.problems, [], name);
        await page.context().close();
    }
});

test("downloads are byte for byte what shadelab render writes", async () => {
    assert.ok(fs.existsSync(nativeBin), `no native shadelab at ${nativeBin}: cargo build --release`);
    const folder = fs.mkdtempSync(path.join(shots, "downloads-"));
    const files = {};
    for (const kind of ["toml", "png", "svg", "pdf"]) {
        // A page of its own for each file: Chromium holds back a page's further downloads
        // that come too soon after its first without a user gesture, and the app starts a
        // download in its next frame, not in the click's own event.
        const page = await open(linked.hash);
        const started = page.waitForEvent("download");
        await menu(page, "file", kind === "toml" ? "save" : `export-${kind}`);
        const download = await started;
        files[kind] = path.join(folder, download.suggestedFilename());
        await download.saveAs(files[kind]);
        assert.deepEqual(page.problems, [], kind);
        await page.context().close();
    }
    assert.equal(path.basename(files.toml), "shadelab.toml");
    assert.equal(fs.readFileSync(files.toml, "utf8"), linked.document);
    const native = path.join(folder, "native");
    execFileSync(nativeBin, ["render", files.toml, "--format", "png,svg,pdf", "-o", native]);
    for (const kind of ["png", "svg", "pdf"]) {
        const browserBytes = fs.readFileSync(files[kind]);
        const nativeBytes = fs.readFileSync(path.join(native, `shadelab.${kind}`));
        assert.ok(browserBytes.equals(nativeBytes),
            `${kind}: ${browserBytes.length} bytes in the browser, ${nativeBytes.length} natively`);
    }
});

test("the benchmark's gold sphere: its frame time in the browser, and the native frame's pixels", async () => {
    const scene = path.join(root, "benches/scenes/gold-sphere-1024.toml");
    const text = fs.readFileSync(scene, "utf8");
    const page = await open();
    const { times, pixels } = await page.evaluate(async (text) => {
        const shadelab = await import("./shadelab-web.js");
        return { times: shadelab.bench_frames(text, 60), pixels: Array.from(shadelab.bench_pixels(text)) };
    }, text);
    assert.equal(times.length, 60);
    assert.ok(times.every((t) => Number.isFinite(t) && t > 0), `frame times ${times}`);
    // The first frames run before the browser has compiled the module's optimized tier.
    const median = (list) => [...list].sort((a, b) => a - b)[Math.floor(list.length / 2)];
    console.log(`# benchmark (benches/scenes/gold-sphere-1024.toml, one thread, wasm simd128): ` +
        `median ${median(times.slice(30)).toFixed(2)} ms per frame over the last 30 of 60 runs ` +
        `(first ${times[0].toFixed(1)} ms, fastest ${Math.min(...times).toFixed(2)} ms)`);
    const folder = fs.mkdtempSync(path.join(shots, "bench-"));
    execFileSync(nativeBin, ["render", scene, "--format", "png", "-o", folder]);
    const native = decodePng(fs.readFileSync(path.join(folder, "gold-sphere-1024.png")));
    assert.equal(pixels.length, native.data.length, "the same size");
    const differing = pixels.filter((value, i) => value !== native.data[i]).length;
    assert.equal(differing, 0, "the browser's frame is the native figure, byte for byte");
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test("diagrams and OBJ files open by file picker and by drag and drop", async () => {
    const page = await open();
    let s = await state(page);
    const chooser = page.waitForEvent("filechooser");
    await menu(page, "file", "open");
    await (await chooser).setFiles([
        path.join(root, "diagrams/obj-soccer-ball.toml"),
        path.join(root, "diagrams/models/soccer_ball.obj"),
    ]);
    await page.waitForFunction(() => document.title.startsWith("obj-soccer-ball"));
    s = await settled(page, Number(s.generation));
    assert.equal(s.error, "", "the picked OBJ goes where the diagram refers to it");
    assert.match(s.message, /opened obj-soccer-ball\.toml/);
    await view(page, "7-picked");

    const toon = fs.readFileSync(path.join(root, "diagrams/toon-sphere.toml"), "utf8");
    await page.evaluate((text) => {
        const transfer = new DataTransfer();
        transfer.items.add(new File([text], "toon-sphere.toml", { type: "application/toml" }));
        const canvas = document.getElementById("shadelab-canvas");
        for (const type of ["dragenter", "dragover", "drop"]) {
            canvas.dispatchEvent(new DragEvent(type, { dataTransfer: transfer, bubbles: true, cancelable: true }));
        }
    }, toon);
    await page.waitForFunction(() => document.title.startsWith("toon-sphere"));
    s = await settled(page, Number(s.generation));
    assert.equal(s.shading, "toon");
    assert.equal(s.error, "");
    await view(page, "7-dropped");
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test("on a phone: the scene fills the width and a touch drag moves the light", async () => {
    // Device scale 1: headless Chromium reports a canvas's devicePixelContentBoxSize in CSS
    // pixels under device-scale emulation, which would make eframe draw at a third of the size.
    const phone = { viewport: { width: 390, height: 844 }, deviceScaleFactor: 1, isMobile: true, hasTouch: true };
    const page = await open("", phone);
    let s = await state(page);
    const v = await target(page, "view");
    await view(page, "8-phone");
    assert.ok(v.w >= 300, `the view is ${v.w} px wide on a 390 px screen`);
    const handle = await target(page, "light-2");
    const cdp = await page.context().newCDPSession(page);
    const touch = (type, x, y) => cdp.send("Input.dispatchTouchEvent", {
        type, touchPoints: type === "touchEnd" ? [] : [{ x, y }],
    });
    await touch("touchStart", handle.cx, handle.cy);
    for (let i = 1; i <= 8; i++) await touch("touchMove", handle.cx + 6 * i, handle.cy + 8 * i);
    await touch("touchEnd");
    s = await settled(page, Number(s.generation));
    assert.notEqual(s.document, defaultDocument, "the touch drag moved the light");
    await view(page, "8-phone-after-touch");
    await page.context().close();
});

// ---- PNG decoding (8-bit RGB or RGBA, not interlaced: what Chromium's screenshots are) ---

function decodePng(buffer) {
    let offset = 8;
    let width, height, colorType;
    const idat = [];
    while (offset < buffer.length) {
        const length = buffer.readUInt32BE(offset);
        const type = buffer.toString("latin1", offset + 4, offset + 8);
        const body = buffer.subarray(offset + 8, offset + 8 + length);
        if (type === "IHDR") {
            width = body.readUInt32BE(0);
            height = body.readUInt32BE(4);
            assert.equal(body[8], 8, "8-bit PNG");
            colorType = body[9];
            assert.equal(body[12], 0, "not interlaced");
        } else if (type === "IDAT") {
            idat.push(body);
        }
        offset += 12 + length;
    }
    const channels = { 2: 3, 6: 4 }[colorType];
    assert.ok(channels, `PNG colour type ${colorType}`);
    const raw = zlib.inflateSync(Buffer.concat(idat));
    const stride = width * channels;
    const pixels = Buffer.alloc(stride * height);
    for (let y = 0; y < height; y++) {
        const filter = raw[y * (stride + 1)];
        const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
        for (let x = 0; x < stride; x++) {
            const a = x >= channels ? pixels[y * stride + x - channels] : 0;
            const b = y > 0 ? pixels[(y - 1) * stride + x] : 0;
            const c = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
            const predictor = [0, a, b, (a + b) >> 1, paeth(a, b, c)][filter];
            pixels[y * stride + x] = (line[x] + predictor) & 255;
        }
    }
    const data = new Uint8Array(width * height * 4);
    for (let i = 0; i < width * height; i++) {
        data.set(pixels.subarray(i * channels, i * channels + 3), i * 4);
        data[i * 4 + 3] = channels === 4 ? pixels[i * channels + 3] : 255;
    }
    return { width, height, data };
}

function paeth(a, b, c) {
    const p = a + b - c;
    const [pa, pb, pc] = [Math.abs(p - a), Math.abs(p - b), Math.abs(p - c)];
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}
