// forage viewer: decodes a forage replay (docs/replay-format.md) and draws
// it on a canvas. The same page plays an embedded replay (mode "replay") or
// follows a live mission over a WebSocket (mode "live", `forage serve`).
// Drawing rules mirror crates/forage-view/src/draw/mod.rs (STYLE below).
"use strict";
(function () {
  const STYLE = {
    floor: "#f4f1e8", grid: "#e2ddcf", wall: "#2b2f36", obstacle: "#5d6572", obstacleEdge: "#394049",
    robotAny: "#37474f", robotFailed: "#b0b0b0", homeAll: "#6d6d6d", base: "#8a8a8a",
    // The state ring: [colour, dashed]; a palette apart from the kinds' colours
    // (the body): black = after a puck, white = carrying one home, yellow =
    // picking up / putting in, grey = not foraging; dashed = wandering.
    behaviours: {
      Start: ["#d0d0d0", true], WanderForObject: ["#111111", true], MoveToObject: ["#111111", false],
      PickUp: ["#ffd600", false], WanderForHome: ["#ffffff", true], MoveToHome: ["#ffffff", false],
      PutIn: ["#ffd600", true], Stop: ["#d0d0d0", false],
    },
    robotEdge: "#263238", legendRingFill: "#8f969e", ringDash: [0.7, 0.45],
    gridStep: 5, maxGridLines: 100, trailSeconds: 15, ring: 0.28, select: "#f2b441",
  };
  const VERSION = 3, OLDEST_VERSION = 1;
  const MAGIC = "FORAGERP";
  const td = new TextDecoder();

  // ------------------------------------------------------------ decoding
  class Cur {
    constructor(b, at) { this.b = b; this.at = at; }
    byte() { if (this.at >= this.b.length) throw new Error("record ends early"); return this.b[this.at++]; }
    u() {
      let v = 0, mul = 1;
      for (;;) {
        const x = this.byte();
        v += (x & 0x7f) * mul;
        if ((x & 0x80) === 0) return v;
        mul *= 128;
      }
    }
    i() { const v = this.u(); return v % 2 === 1 ? -(v + 1) / 2 : v / 2; }
    opt() { const v = this.u(); return v === 0 ? -1 : v - 1; }
    f32() { const dv = new DataView(this.b.buffer, this.b.byteOffset + this.at, 4); this.at += 4; return dv.getFloat32(0, true); }
  }

  function puckState(c) {
    const code = c.byte();
    return code === 0 ? [0, -1] : [code, c.u()];
  }

  // A replay being read: bytes grow (live), records are indexed as they complete.
  class Replay {
    constructor() {
      this.buf = new Uint8Array(1 << 16); this.len = 0; this.header = null; this.parsed = 0;
      this.frames = []; // {off, bodyAt, len, key, step}
      this.end = null; this.deliveries = []; // {step, robot}
    }
    append(bytes) {
      if (this.len + bytes.length > this.buf.length) {
        let n = this.buf.length; while (n < this.len + bytes.length) n *= 2;
        const nb = new Uint8Array(n); nb.set(this.buf.subarray(0, this.len)); this.buf = nb;
      }
      this.buf.set(bytes, this.len); this.len += bytes.length;
      this.scan();
    }
    scan() {
      const b = this.buf.subarray(0, this.len);
      if (!this.header) {
        if (this.len < 16) return;
        const magic = String.fromCharCode(...b.subarray(0, 8));
        if (magic !== MAGIC) throw new Error("not a forage replay");
        const dv = new DataView(b.buffer, 0, 16);
        const version = dv.getUint32(8, true), hlen = dv.getUint32(12, true);
        if (version < OLDEST_VERSION || version > VERSION) throw new Error("replay format version " + version + ", this page reads " + OLDEST_VERSION + " to " + VERSION);
        // Version 2: a CRC-32 after every record (checked by forage when it
        // read the file or wrote the stream), the frame index before every frame.
        this.version = version;
        if (this.len < 16 + hlen) return;
        this.header = JSON.parse(td.decode(b.subarray(16, 16 + hlen)));
        this.parsed = 16 + hlen;
      }
      while (this.parsed < this.len) {
        const c = new Cur(b, this.parsed + 1);
        let n;
        try { n = c.u(); } catch (e) { return; }
        const crc = this.version >= 2 ? 4 : 0;
        if (c.at + n + crc > this.len) return;
        const tag = b[this.parsed];
        if (tag === 69) { // 'E'
          this.end = JSON.parse(td.decode(b.subarray(c.at, c.at + n)));
        } else {
          const bc = new Cur(b, c.at);
          if (this.version >= 2) bc.u(); // the frame index
          const f = { off: this.parsed, bodyAt: bc.at, len: n, key: tag === 75 };
          f.step = bc.u();
          const ne = bc.u();
          for (let k = 0; k < ne; k++) {
            const e = readEvent(bc);
            if (e.type === 1) this.deliveries.push({ step: f.step, robot: e.robot, puck: e.puck });
          }
          this.frames.push(f);
        }
        this.parsed = c.at + n + crc;
      }
    }
    time(i) { return this.frames[i].step * this.header.dt; }
    // Decodes frame i into st (holding frame i-1 for a delta).
    decode(i, st) {
      const f = this.frames[i], c = new Cur(this.buf, f.bodyAt), h = this.header;
      st.step = c.u();
      st.events = [];
      const ne = c.u();
      for (let k = 0; k < ne; k++) st.events.push(readEvent(c));
      const nr = c.u();
      const fullRobot = () => ({ x: c.i(), y: c.i(), heading: c.byte(), state: c.u(), alive: c.byte() !== 0, target: c.opt(), carrying: c.opt(), speciality: c.opt(), vx: 0, vy: 0 });
      if (f.key) {
        st.robots = [];
        for (let k = 0; k < nr; k++) st.robots.push(fullRobot());
      } else {
        const old = st.robots.length;
        const bm = c.at; c.at += Math.ceil(old / 8);
        for (let k = 0; k < old; k++) {
          const r = st.robots[k], px = r.x, py = r.y;
          r.x += r.vx; r.y += r.vy;
          if (this.buf[bm + (k >> 3)] & (1 << (k & 7))) {
            r.x += c.i(); r.y += c.i();
            r.heading = (((r.heading + c.i()) % 256) + 256) % 256;
          }
          r.vx = r.x - px; r.vy = r.y - py;
        }
        for (let k = old; k < nr; k++) st.robots.push(fullRobot());
        const nc = c.u();
        for (let k = 0; k < nc; k++) {
          const r = st.robots[c.u()], fld = c.byte(), v = c.u();
          if (fld === 0) r.state = v; else if (fld === 1) r.alive = v !== 0;
          else if (fld === 2) r.target = v - 1; else if (fld === 3) r.carrying = v - 1;
        }
      }
      const np = c.u();
      if (f.key) st.pucks = [];
      for (let k = st.pucks.length; k < np; k++) {
        st.pucks.push({ kind: c.u(), shape: c.byte(), size: c.f32(), radius: c.f32(), x: 0, y: 0, s: 0, arg: -1 });
      }
      if (f.key) {
        for (const p of st.pucks) { [p.s, p.arg] = puckState(c); p.x = c.i(); p.y = c.i(); }
      } else {
        const n = c.u();
        for (let k = 0; k < n; k++) {
          const p = st.pucks[c.u()];
          [p.s, p.arg] = puckState(c); p.x = c.i(); p.y = c.i();
        }
      }
      const no = c.u();
      if (f.key) st.obstacles = [];
      const q = h.quantum;
      for (let k = st.obstacles.length; k < no; k++) {
        const t = c.byte();
        if (t === 0) st.obstacles.push({ circle: true, x: c.i() * q, y: c.i() * q, r: c.i() * q });
        else st.obstacles.push({ circle: false, x0: c.i() * q, y0: c.i() * q, x1: c.i() * q, y1: c.i() * q });
      }
    }
  }

  function readEvent(c) {
    const t = c.byte();
    if (t === 1) return { type: 1, puck: c.u(), robot: c.opt(), home: c.u() };
    if (t === 2) return { type: 2, robot: c.u() };
    if (t === 3) return { type: 3, first: c.u(), count: c.u() };
    if (t === 4) return { type: 4, index: c.u() };
    if (t === 5) return { type: 5, first: c.u(), count: c.u() };
    throw new Error("unknown event " + t);
  }

  // A cursor over the replay: the current frame's state plus recent positions for trails.
  class Player {
    constructor(replay) { this.r = replay; this.i = -1; this.st = { robots: [], pucks: [], obstacles: [], events: [] }; this.trail = []; }
    trailFrames() { const h = this.r.header; return Math.max(1, Math.round(STYLE.trailSeconds / (h.dt * h.record_every))); }
    pushTrail() {
      const n = this.st.robots.length, xs = new Float32Array(n), ys = new Float32Array(n), q = this.r.header.quantum;
      for (let k = 0; k < n; k++) { xs[k] = this.st.robots[k].x * q; ys[k] = this.st.robots[k].y * q; }
      this.trail.push({ xs, ys });
      const m = this.trailFrames();
      if (this.trail.length > m) this.trail.splice(0, this.trail.length - m);
    }
    seek(i) {
      i = Math.max(0, Math.min(i, this.r.frames.length - 1));
      if (i === this.i) return;
      if (i === this.i + 1) { this.r.decode(i, this.st); this.i = i; this.pushTrail(); return; }
      if (i > this.i && i - this.i < 40) { while (this.i < i) this.seek(this.i + 1); return; }
      let k = Math.max(0, i - this.trailFrames());
      while (k > 0 && !this.r.frames[k].key) k--;
      this.trail = [];
      for (let j = k; j <= i; j++) { this.r.decode(j, this.st); this.pushTrail(); }
      this.i = i;
    }
  }

  // ------------------------------------------------------------ page state
  const $ = (id) => document.getElementById(id);
  const mode = document.body.dataset.mode;
  const canvas = $("arena"), ctx = canvas.getContext("2d");
  const chart = $("chart"), cctx = chart.getContext("2d");
  let replay = new Replay(), player = new Player(replay);
  let playing = false, speed = 10, simClock = 0, lastTick = null, selected = -1, follow = true;
  let robotsDrawn = 0, view = { k: 1, ox: 0, oy: 0 }, drag = null, ws = null, liveStatus = {};
  let tableRows = [];

  const hexA = (hex, a) => {
    const n = parseInt(hex.slice(1), 16);
    return "rgba(" + ((n >> 16) & 255) + "," + ((n >> 8) & 255) + "," + (n & 255) + "," + a + ")";
  };
  const kindColour = (k) => (replay.header.kinds[k] || { colour: "#888888" }).colour;
  const robotColour = (r) => (r.speciality >= 0 ? kindColour(r.speciality) : STYLE.robotAny);
  const behaviourOf = (r) => replay.header.behaviours[r.state] || "Start";
  let legendSpecialities = "";
  const ringOf = (b) => STYLE.behaviours[b] || ["#d0d0d0", true];
  // A swatch: a body disc in a kind's colour, or a state's ring.
  const bodySwatch = (c) => '<span class="sw" style="background:' + c + '"></span>';
  const ringSwatch = (b) => { const [c, d] = ringOf(b); return '<span class="sw ring" style="border-color:' + c + ";border-style:" + (d ? "dashed" : "solid") + '"></span>'; };

  function setMessage(m) { $("message").textContent = m || ""; }

  function init() {
    const h = replay.header;
    $("title").textContent = h.scenario + " · seed " + h.seed;
    document.title = "forage · " + h.scenario;
    const sel = $("puck-kind");
    sel.innerHTML = "";
    h.kinds.forEach((k, i) => { const o = document.createElement("option"); o.value = i; o.textContent = k.name; o.style.color = k.colour; sel.appendChild(o); });
    $("seed").value = h.seed;
    // The legend: body = speciality (the kinds the robots specialise in, or
    // "any kind"), ring = state (each state of the robots' machine, drawn
    // with its behaviour's ring; draw/legend.rs does the same).
    const lg = $("legend");
    lg.innerHTML = "";
    const group = (title, cls) => { const g = document.createElement("div"); g.className = "legend-group " + cls; g.innerHTML = '<span class="lt">' + title + "</span>"; lg.appendChild(g); return g; };
    const item = (g, html) => { const s = document.createElement("span"); s.className = "li"; s.innerHTML = html; g.appendChild(s); };
    group("body = speciality", "bodies");
    legendSpecialities = "";
    const rings = group("ring = state", "rings");
    const listed = new Set();
    h.states.forEach((s, i) => { if (!listed.has(s)) { listed.add(s); item(rings, ringSwatch(h.behaviours[i] || "Start") + s); } });
    tableRows = [];
    $("robot-table").querySelector("tbody").innerHTML = "";
    resize();
  }

  function resize() {
    const rect = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(rect.width * dpr));
    canvas.height = Math.max(1, Math.round(rect.height * dpr));
    if (!replay.header) return;
    const [x0, y0, x1, y1] = replay.header.arena, m = 12 * dpr;
    const k = Math.min((canvas.width - 2 * m) / (x1 - x0), (canvas.height - 2 * m) / (y1 - y0));
    view = { k, ox: (canvas.width - k * (x1 - x0)) / 2 - k * x0, oy: (canvas.height + k * (y1 - y0)) / 2 + k * y0, dpr };
    draw();
  }
  const sx = (x) => view.ox + x * view.k;
  const sy = (y) => view.oy - y * view.k;
  const toWorld = (px, py) => [(px * view.dpr - view.ox) / view.k, (view.oy - py * view.dpr) / view.k];

  function puckPath(shape, x, y, r) {
    ctx.beginPath();
    if (shape === 1) { const a = r * 0.88; ctx.rect(sx(x - a), sy(y + a), 2 * a * view.k, 2 * a * view.k); }
    else if (shape === 2) {
      const kk = r * 1.2;
      for (let i = 0; i < 3; i++) {
        const a = Math.PI / 2 + i * 2 * Math.PI / 3, px = sx(x + kk * Math.cos(a)), py = sy(y + kk * Math.sin(a));
        if (i === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
      }
      ctx.closePath();
    } else ctx.arc(sx(x), sy(y), r * view.k, 0, 2 * Math.PI);
  }
  function drawPuck(p, alpha) {
    const q = replay.header.quantum;
    puckPath(p.shape, p.x * q, p.y * q, p.radius);
    ctx.fillStyle = hexA(kindColour(p.kind), alpha); ctx.fill();
    ctx.strokeStyle = "rgba(0,0,0," + 0.45 * alpha + ")"; ctx.lineWidth = p.radius * 0.18 * view.k; ctx.stroke();
  }

  // Grid spacing for an arena `extent` m across: 5 m times the smallest
  // power of ten that keeps it within maxGridLines lines (draw/mod.rs grid_step).
  function gridStep(extent) {
    if (!isFinite(extent)) return Infinity;
    let step = STYLE.gridStep;
    while (extent / step > STYLE.maxGridLines) step *= 10;
    return step;
  }

  function draw() {
    const h = replay.header;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!h) return;
    const st = player.st, q = h.quantum, k = view.k;
    const [x0, y0, x1, y1] = h.arena;
    ctx.lineCap = "round"; ctx.lineJoin = "round";
    ctx.fillStyle = STYLE.floor; ctx.fillRect(sx(x0), sy(y1), (x1 - x0) * k, (y1 - y0) * k);
    ctx.strokeStyle = STYLE.grid; ctx.lineWidth = 0.05 * k;
    ctx.beginPath();
    const gs = gridStep(Math.max(x1 - x0, y1 - y0));
    for (let gx = x0 + gs; gx < x1 - 1e-9; gx += gs) { ctx.moveTo(sx(gx), sy(y0)); ctx.lineTo(sx(gx), sy(y1)); }
    for (let gy = y0 + gs; gy < y1 - 1e-9; gy += gs) { ctx.moveTo(sx(x0), sy(gy)); ctx.lineTo(sx(x1), sy(gy)); }
    ctx.stroke();
    // Home base.
    ctx.setLineDash([0.3 * k, 0.2 * k]);
    ctx.strokeStyle = STYLE.base; ctx.lineWidth = 0.08 * k;
    ctx.beginPath(); ctx.arc(sx(h.start[0]), sy(h.start[1]), h.robot_radius * 1.6 * k, 0, 2 * Math.PI); ctx.stroke();
    ctx.setLineDash([]);
    // Homes.
    for (const home of h.homes) {
      const c = home.accepts && home.accepts.length === 1 ? kindColour(home.accepts[0]) : STYLE.homeAll;
      ctx.beginPath();
      if (home.rect) ctx.rect(sx(home.rect[0]), sy(home.rect[3]), (home.rect[2] - home.rect[0]) * k, (home.rect[3] - home.rect[1]) * k);
      else ctx.arc(sx(home.pos[0]), sy(home.pos[1]), home.radius * k, 0, 2 * Math.PI);
      ctx.fillStyle = hexA(c, 0.18); ctx.fill();
      ctx.strokeStyle = c; ctx.lineWidth = 0.12 * k; ctx.stroke();
    }
    // Obstacles.
    for (const o of st.obstacles) {
      ctx.beginPath();
      if (o.circle) ctx.arc(sx(o.x), sy(o.y), o.r * k, 0, 2 * Math.PI);
      else ctx.rect(sx(o.x0), sy(o.y1), (o.x1 - o.x0) * k, (o.y1 - o.y0) * k);
      ctx.fillStyle = STYLE.obstacle; ctx.fill();
      ctx.strokeStyle = STYLE.obstacleEdge; ctx.lineWidth = 0.08 * k; ctx.stroke();
    }
    // Trails.
    const tr = player.trail;
    if (tr.length > 1) {
      ctx.lineWidth = 0.09 * k;
      for (let i = 0; i < st.robots.length; i++) {
        ctx.beginPath();
        let started = false;
        for (const f of tr) {
          if (i >= f.xs.length) continue;
          if (!started) { ctx.moveTo(sx(f.xs[i]), sy(f.ys[i])); started = true; } else ctx.lineTo(sx(f.xs[i]), sy(f.ys[i]));
        }
        ctx.strokeStyle = hexA(robotColour(st.robots[i]), i === selected ? 0.7 : 0.3);
        ctx.stroke();
      }
    }
    // Pucks.
    for (const p of st.pucks) {
      if (p.s === 2) continue;
      drawPuck(p, p.s === 3 ? 0.35 : 1);
      if (p.s === 1) {
        ctx.setLineDash([0.3 * k, 0.2 * k]);
        ctx.beginPath(); ctx.arc(sx(p.x * q), sy(p.y * q), (p.radius + 0.18) * k, 0, 2 * Math.PI);
        ctx.strokeStyle = hexA(STYLE.wall, 0.6); ctx.lineWidth = 0.06 * k; ctx.stroke();
        ctx.setLineDash([]);
      }
    }
    // Selected robot: line to its target, target highlighted.
    const sel = st.robots[selected];
    if (sel && sel.target >= 0 && st.pucks[sel.target]) {
      const p = st.pucks[sel.target];
      ctx.setLineDash([0.4 * k, 0.25 * k]);
      ctx.strokeStyle = STYLE.select; ctx.lineWidth = 0.1 * k;
      ctx.beginPath(); ctx.moveTo(sx(sel.x * q), sy(sel.y * q)); ctx.lineTo(sx(p.x * q), sy(p.y * q)); ctx.stroke();
      ctx.setLineDash([]);
      ctx.lineWidth = 0.16 * k;
      ctx.beginPath(); ctx.arc(sx(p.x * q), sy(p.y * q), (p.radius + 0.35) * k, 0, 2 * Math.PI); ctx.stroke();
    }
    // Robots.
    robotsDrawn = 0;
    const rad = h.robot_radius;
    for (let i = 0; i < st.robots.length; i++) {
      const r = st.robots[i], x = r.x * q, y = r.y * q, a = r.heading / 256 * 2 * Math.PI;
      if (i === selected) {
        ctx.beginPath(); ctx.arc(sx(x), sy(y), rad * 1.55 * k, 0, 2 * Math.PI);
        ctx.fillStyle = hexA(STYLE.select, 0.35); ctx.fill();
        ctx.strokeStyle = STYLE.select; ctx.lineWidth = 0.12 * k; ctx.stroke();
      }
      ctx.beginPath(); ctx.arc(sx(x), sy(y), rad * (1 - STYLE.ring) * k, 0, 2 * Math.PI);
      ctx.fillStyle = r.alive ? robotColour(r) : STYLE.robotFailed; ctx.fill();
      const [ringColour, dashed] = r.alive ? ringOf(behaviourOf(r)) : [STYLE.robotFailed, false];
      ctx.beginPath(); ctx.arc(sx(x), sy(y), rad * (1 - STYLE.ring / 2) * k, 0, 2 * Math.PI);
      ctx.strokeStyle = ringColour; ctx.lineWidth = rad * STYLE.ring * k;
      ctx.setLineDash(dashed ? [STYLE.ringDash[0] * rad * k, STYLE.ringDash[1] * rad * k] : []);
      ctx.stroke(); ctx.setLineDash([]);
      ctx.beginPath(); ctx.arc(sx(x), sy(y), rad * k, 0, 2 * Math.PI);
      ctx.strokeStyle = hexA(STYLE.robotEdge, 0.85); ctx.lineWidth = rad * 0.08 * k; ctx.stroke();
      ctx.beginPath(); ctx.moveTo(sx(x), sy(y)); ctx.lineTo(sx(x + Math.cos(a) * rad * 0.85), sy(y + Math.sin(a) * rad * 0.85));
      ctx.strokeStyle = "rgba(255,255,255,0.9)"; ctx.lineWidth = rad * 0.16 * k; ctx.stroke();
      if (!r.alive) {
        const d = rad * 0.5;
        ctx.strokeStyle = "rgb(200,30,30)"; ctx.lineWidth = rad * 0.18 * k;
        ctx.beginPath(); ctx.moveTo(sx(x - d), sy(y - d)); ctx.lineTo(sx(x + d), sy(y + d));
        ctx.moveTo(sx(x - d), sy(y + d)); ctx.lineTo(sx(x + d), sy(y - d)); ctx.stroke();
      }
      if (r.carrying >= 0 && st.pucks[r.carrying]) {
        const p = st.pucks[r.carrying], dd = rad + p.radius;
        drawPuck({ ...p, x: (x + Math.cos(a) * dd) / q, y: (y + Math.sin(a) * dd) / q }, 1);
      }
      robotsDrawn++;
    }
    if (st.robots.length <= 60 && k > 9) {
      ctx.font = Math.round(0.75 * k) + "px system-ui, sans-serif";
      ctx.textAlign = "center"; ctx.textBaseline = "middle";
      ctx.fillStyle = "#ffffff";
      for (let i = 0; i < st.robots.length; i++) { const r = st.robots[i]; ctx.fillText(String(i), sx(r.x * q), sy(r.y * q) + 0.05 * k); }
    }
    ctx.strokeStyle = STYLE.wall; ctx.lineWidth = 0.25 * k;
    ctx.strokeRect(sx(x0), sy(y1), (x1 - x0) * k, (y1 - y0) * k);
    if (drag && drag.moved) {
      ctx.setLineDash([6, 4]); ctx.strokeStyle = "#c62828"; ctx.lineWidth = 2 * (view.dpr || 1);
      ctx.fillStyle = "rgba(93,101,114,0.5)";
      const [ax, ay] = drag.a, [bx, by] = drag.b;
      ctx.fillRect(sx(Math.min(ax, bx)), sy(Math.max(ay, by)), Math.abs(bx - ax) * k, Math.abs(by - ay) * k);
      ctx.strokeRect(sx(Math.min(ax, bx)), sy(Math.max(ay, by)), Math.abs(bx - ax) * k, Math.abs(by - ay) * k);
      ctx.setLineDash([]);
    }
  }

  function drawChart() {
    const w = chart.clientWidth || 300, hgt = chart.clientHeight || 110, dpr = window.devicePixelRatio || 1;
    if (chart.width !== Math.round(w * dpr)) { chart.width = Math.round(w * dpr); chart.height = Math.round(hgt * dpr); }
    const c = cctx; c.setTransform(dpr, 0, 0, dpr, 0, 0); c.clearRect(0, 0, w, hgt);
    if (!replay.header || replay.frames.length === 0) return;
    const total = Math.max(1, player.st.pucks.length, totalPucks());
    const tEnd = Math.max(1, replay.time(replay.frames.length - 1));
    const L = 30, R = 8, T = 10, B = 18, pw = w - L - R, ph = hgt - T - B;
    c.strokeStyle = "#4a5260"; c.lineWidth = 1; c.strokeRect(L, T, pw, ph);
    c.fillStyle = "#9aa1ad"; c.font = "10px system-ui, sans-serif"; c.textAlign = "right"; c.textBaseline = "middle";
    c.fillText(String(total), L - 4, T); c.fillText("0", L - 4, T + ph);
    c.textAlign = "left"; c.textBaseline = "top"; c.fillText("deliveries over time", L + 4, T + 2);
    c.textAlign = "right"; c.fillText(tEnd.toFixed(0) + " s", L + pw, T + ph + 4);
    const dt = replay.header.dt;
    c.beginPath(); c.moveTo(L, T + ph);
    let n = 0;
    for (const d of replay.deliveries) {
      const x = L + pw * (d.step * dt) / tEnd;
      c.lineTo(x, T + ph - ph * n / total); n++; c.lineTo(x, T + ph - ph * n / total);
    }
    c.lineTo(L + pw, T + ph - ph * n / total);
    c.strokeStyle = "#f2b441"; c.lineWidth = 1.5; c.stroke();
    const now = replay.time(Math.max(0, player.i));
    const xn = L + pw * now / tEnd;
    c.strokeStyle = "#e9e6dc88"; c.beginPath(); c.moveTo(xn, T); c.lineTo(xn, T + ph); c.stroke();
  }
  function totalPucks() { return replay.end ? replay.end.pucks : player.st.pucks.length; }

  // The legend's bodies: the specialities of the robots on show (robots
  // join during a mission), rebuilt when that set changes.
  function updateLegendBodies(st, h) {
    const specs = [...new Set(st.robots.map((r) => r.speciality))].sort((a, b) => a - b);
    const key = specs.join(",");
    if (key === legendSpecialities) return;
    legendSpecialities = key;
    const g = document.querySelector("#legend .bodies");
    if (!g) return;
    g.querySelectorAll(".li").forEach((e) => e.remove());
    for (const sp of specs) {
      const s = document.createElement("span"); s.className = "li";
      s.innerHTML = bodySwatch(sp >= 0 ? kindColour(sp) : STYLE.robotAny) + (sp >= 0 ? h.kinds[sp].name : "any kind");
      g.appendChild(s);
    }
  }

  function updatePanel() {
    const st = player.st, h = replay.header;
    updateLegendBodies(st, h);
    if (!h) return;
    const t = player.i >= 0 ? replay.time(player.i) : 0;
    let delivered = 0;
    for (const p of st.pucks) if (p.s === 3) delivered++;
    $("time").textContent = t.toFixed(1);
    $("clock").textContent = t.toFixed(1) + " s";
    $("delivered").textContent = delivered;
    $("total").textContent = st.pucks.length;
    const working = st.robots.filter((r) => r.alive).length;
    $("robots").textContent = working === st.robots.length ? String(working) : working + " of " + st.robots.length + " working";
    const sc = $("scrubber");
    sc.max = Math.max(0, replay.frames.length - 1);
    sc.value = Math.max(0, player.i);
    const atEnd = player.i === replay.frames.length - 1;
    let status = "";
    if (replay.end && atEnd) status = "mission ended: " + replay.end.end_reason.replace(/_/g, " ") + " at " + replay.end.time.toFixed(1) + " s";
    else if (mode === "live") status = liveStatus.paused ? "paused" : (liveStatus.ended ? "mission ended: " + liveStatus.ended.replace(/_/g, " ") : "running");
    $("status").textContent = status;
    const icon = isPlaying() ? "M3 2h4v12H3zM9 2h4v12H9z" : "M4 2v12l10-6z";
    if ($("play").dataset.icon !== icon) { $("play").dataset.icon = icon; $("play").innerHTML = '<svg viewBox="0 0 16 16" width="14" height="14" aria-hidden="true"><path fill="currentColor" d="' + icon + '"/></svg>'; }
    // Per-robot table: delivered counts from the delivery events up to now.
    const per = new Array(st.robots.length).fill(0);
    for (const d of replay.deliveries) { if (d.step > st.step) break; if (d.robot >= 0 && d.robot < per.length) per[d.robot]++; }
    const tb = $("robot-table").querySelector("tbody");
    const maxRows = 200;
    while (tableRows.length < Math.min(st.robots.length, maxRows)) {
      const i = tableRows.length, tr = document.createElement("tr");
      tr.innerHTML = "<td></td><td></td><td></td><td></td>";
      tr.addEventListener("click", () => { selected = selected === i ? -1 : i; draw(); updatePanel(); });
      tb.appendChild(tr); tableRows.push(tr);
    }
    for (let i = 0; i < tableRows.length; i++) {
      const r = st.robots[i], tr = tableRows[i], cells = tr.children;
      if (!r) continue;
      const kind = r.speciality >= 0 ? h.kinds[r.speciality].name : "any";
      const stateName = h.states[r.state] || "?";
      const txt = [String(i), kind, r.alive ? stateName : "failed", String(per[i])];
      cells[0].textContent = txt[0];
      if (cells[1].dataset.v !== kind) { cells[1].dataset.v = kind; cells[1].innerHTML = '<span class="sw" style="background:' + robotColour(r) + '"></span>' + kind; }
      const beh = behaviourOf(r);
      const key = txt[2] + beh;
      if (cells[2].dataset.v !== key) { cells[2].dataset.v = key; cells[2].innerHTML = (r.alive ? ringSwatch(beh) : bodySwatch(STYLE.robotFailed)) + txt[2]; }
      cells[3].textContent = txt[3];
      tr.className = (i === selected ? "sel " : "") + (r.alive ? "" : "failed");
    }
    drawChart();
  }

  function show(i) { player.seek(i); draw(); updatePanel(); }
  function isPlaying() { return mode === "live" ? !liveStatus.paused && follow : playing; }

  // ------------------------------------------------------------ playback
  function tick(ts) {
    requestAnimationFrame(tick);
    if (!replay.header || replay.frames.length === 0) { lastTick = ts; return; }
    const last = replay.frames.length - 1;
    if (mode === "live") {
      if (follow && player.i !== last) show(last);
      lastTick = ts; return;
    }
    if (!playing) { lastTick = ts; return; }
    const dtReal = lastTick === null ? 0 : Math.min(0.25, (ts - lastTick) / 1000);
    lastTick = ts;
    simClock += dtReal * speed;
    let i = player.i;
    while (i < last && replay.time(i + 1) <= simClock + 1e-9) i++;
    if (i !== player.i) show(i);
    if (player.i >= last) { playing = false; updatePanel(); }
  }

  function togglePlay() {
    if (mode === "live") {
      if (!follow) { follow = true; send({ cmd: "resume" }); return; }
      send({ cmd: liveStatus.paused ? "resume" : "pause" });
      return;
    }
    if (player.i >= replay.frames.length - 1) { show(0); }
    playing = !playing;
    simClock = replay.time(Math.max(0, player.i));
    lastTick = null;
    updatePanel();
  }
  function stepBy(d) {
    if (mode === "live" && d > 0 && player.i === replay.frames.length - 1) { send({ cmd: "step" }); return; }
    if (mode === "live") follow = false;
    playing = false;
    show(player.i + d);
    simClock = replay.time(player.i);
  }

  $("play").addEventListener("click", togglePlay);
  $("back").addEventListener("click", () => stepBy(-1));
  $("fwd").addEventListener("click", () => stepBy(1));
  $("follow").addEventListener("click", () => { follow = true; show(replay.frames.length - 1); });
  $("speed").addEventListener("change", (e) => {
    speed = parseFloat(e.target.value);
    if (mode === "live") send({ cmd: "speed", value: speed });
  });
  $("scrubber").addEventListener("input", (e) => {
    if (mode === "live") follow = false;
    show(parseInt(e.target.value, 10));
    simClock = replay.time(player.i);
  });
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" && e.target.type === "number") return;
    if (e.key === " ") { e.preventDefault(); togglePlay(); }
    else if (e.key === "ArrowRight") stepBy(1);
    else if (e.key === "ArrowLeft") stepBy(-1);
  });
  window.addEventListener("resize", resize);

  // Picking and the live tools.
  function robotAt(wx, wy) {
    const st = player.st, q = replay.header.quantum, rr = replay.header.robot_radius * 1.2;
    let best = -1, bd = Infinity;
    st.robots.forEach((r, i) => { const d = Math.hypot(r.x * q - wx, r.y * q - wy); if (d < rr && d < bd) { bd = d; best = i; } });
    return best;
  }
  const tool = () => (document.querySelector('input[name="tool"]:checked') || { value: "select" }).value;
  canvas.addEventListener("mousedown", (e) => {
    if (!replay.header) return;
    $("tip").style.display = "none";
    const [wx, wy] = toWorld(e.offsetX, e.offsetY);
    const t = mode === "live" ? tool() : "select";
    if (t === "obstacle") { drag = { a: [wx, wy], b: [wx, wy], moved: false }; return; }
    if (t === "puck") { send({ cmd: "add_puck", kind: parseInt($("puck-kind").value, 10) || 0, x: wx, y: wy }); return; }
    const r = robotAt(wx, wy);
    if (t === "fail") { if (r >= 0) send({ cmd: "fail_robot", robot: r }); else setMessage("click a robot to fail it"); return; }
    selected = r === selected ? -1 : r;
    draw(); updatePanel();
  });
  canvas.addEventListener("mousemove", (e) => {
    if (!replay.header) return;
    const [wx, wy] = toWorld(e.offsetX, e.offsetY);
    if (drag) { drag.b = [wx, wy]; drag.moved = Math.hypot(wx - drag.a[0], wy - drag.a[1]) > 0.2; draw(); return; }
    const r = robotAt(wx, wy), tip = $("tip");
    if (r >= 0) {
      const rb = player.st.robots[r], h = replay.header;
      tip.textContent = "robot " + r + " · " + (rb.speciality >= 0 ? h.kinds[rb.speciality].name : "any") + " · " + (rb.alive ? h.states[rb.state] : "failed") + (rb.carrying >= 0 ? " · carrying puck " + rb.carrying : rb.target >= 0 ? " · target puck " + rb.target : "");
      tip.style.display = "block"; tip.style.left = (e.offsetX + 14) + "px"; tip.style.top = (e.offsetY + 10) + "px";
    } else tip.style.display = "none";
  });
  window.addEventListener("mouseup", () => {
    if (!drag) return;
    const d = drag; drag = null;
    if (d.moved) {
      send({ cmd: "add_obstacle", min: [Math.min(d.a[0], d.b[0]), Math.min(d.a[1], d.b[1])], max: [Math.max(d.a[0], d.b[0]), Math.max(d.a[1], d.b[1])] });
    } else {
      send({ cmd: "add_obstacle", centre: d.a, radius: 1.0 });
    }
    draw();
  });
  // The seed goes as typed (digits keep every digit; anything else is sent as
  // text): the server says what is wrong with it rather than guessing.
  $("restart").addEventListener("click", () => {
    const v = $("seed").value.trim();
    if (ws && ws.readyState === 1) ws.send(/^[0-9]{1,25}$/.test(v) ? '{"cmd":"restart","seed":' + v + "}" : JSON.stringify({ cmd: "restart", seed: v }));
  });

  // ------------------------------------------------------------ live
  function send(m) { if (ws && ws.readyState === 1) ws.send(JSON.stringify(m)); }
  function connect() {
    // The token of the URL `forage serve` printed goes with every request.
    const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws" + location.search;
    // Every connection streams the recording from its start.
    if (replay.header) { replay = new Replay(); player = new Player(replay); }
    ws = new WebSocket(url);
    ws.binaryType = "arraybuffer";
    $("conn").textContent = "connecting…";
    ws.onopen = () => { $("conn").textContent = "connected to " + location.host; send({ cmd: "speed", value: speed }); };
    ws.onclose = (e) => {
      $("conn").textContent = "disconnected" + (e.reason ? ": " + e.reason : "");
      // 1013: the server has all the viewers it serves; try again later.
      setTimeout(connect, e.code === 1013 ? 10000 : 1000);
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === "string") {
        const m = JSON.parse(ev.data);
        if (m.type === "reset") { replay = new Replay(); player = new Player(replay); selected = -1; follow = true; }
        else if (m.type === "status") { liveStatus = m; }
        else if (m.type === "error") setMessage(m.message);
        else if (m.type === "ok") setMessage(m.message || "");
        updatePanel();
        return;
      }
      const hadHeader = !!replay.header;
      replay.append(new Uint8Array(ev.data));
      if (!hadHeader && replay.header) init();
    };
  }

  // ------------------------------------------------------------ start
  // Test and scripting hook.
  window.forage = {
    state: () => ({
      mode, frame: player.i, frames: replay.frames.length, time: player.i >= 0 ? replay.time(player.i) : 0,
      delivered: player.st.pucks.filter((p) => p.s === 3).length, total: player.st.pucks.length,
      robotsDrawn, robots: player.st.robots.length, playing: isPlaying(), ended: replay.end ? replay.end.end_reason : liveStatus.ended || null,
      selected, paused: !!liveStatus.paused, obstacles: player.st.obstacles.length,
      alive: player.st.robots.filter((r) => r.alive).length, message: $("message").textContent,
    }),
    seek: (i) => show(i),
    select: (i) => { selected = i; draw(); updatePanel(); },
    toScreen: (x, y) => { const r = canvas.getBoundingClientRect(); return [r.left + sx(x) / view.dpr, r.top + sy(y) / view.dpr]; },
    header: () => replay.header,
    robots: () => player.st.robots.map((r) => ({ x: r.x * replay.header.quantum, y: r.y * replay.header.quantum, state: replay.header.states[r.state], alive: r.alive, target: r.target, carrying: r.carrying, behaviour: behaviourOf(r), speciality: r.speciality, heading: r.heading / 256 * 2 * Math.PI })),
    // For tests: the drawing rules, and the arena canvas's pixel at (x, y) metres.
    style: () => STYLE,
    pixel: (x, y) => Array.from(ctx.getImageData(Math.round(sx(x)), Math.round(sy(y)), 1, 1).data),
    pucks: () => player.st.pucks.map((p) => ({ kind: p.kind, x: p.x * replay.header.quantum, y: p.y * replay.header.quantum, state: ["free", "claimed", "carried", "delivered"][p.s] })),
  };

  if (mode === "live") {
    $("save").href = "scenario.toml" + location.search;
    speed = 4;
    $("speed").value = "5";
    speed = 5;
    connect();
  } else {
    $("speed").value = "10";
    try {
      const text = $("replay-data").textContent.replace(/\s+/g, "");
      const bin = atob(text), bytes = new Uint8Array(bin.length);
      for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
      replay.append(bytes);
      if (!replay.header) throw new Error("the embedded replay is truncated");
      init();
      show(0);
    } catch (e) {
      $("status").textContent = "cannot read the replay: " + e.message;
    }
  }
  new ResizeObserver(resize).observe(canvas);
  requestAnimationFrame(tick);
})();
