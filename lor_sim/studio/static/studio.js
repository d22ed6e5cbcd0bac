// The studio page: every control sends one JSON message over /ws (README, "The studio");
// everything shown comes from the server's messages.
"use strict";
const $ = (id) => document.getElementById(id);
const studio = { ws: null, welcome: null, status: null, role: null, log: [], presses: [], latencies: [] };
window.studio = studio;

const VERBS = { T: "Touch", K: "Kick", G: "Grasp" };
const SIDES = { L: "Left", R: "Right" };
function actionName(a) {
  const side = SIDES[a.slice(1)] || `slot ${a.slice(1)}`;
  return `${VERBS[a[0]] || a[0]} ${side}`;
}

function log(text, cls) {
  const li = document.createElement("li");
  li.textContent = `${new Date().toISOString().slice(11, 23)} ${text}`;
  if (cls) li.className = cls;
  $("log").prepend(li);
  studio.log.push(text);
}

function send(message) {
  if (!studio.ws || studio.ws.readyState !== WebSocket.OPEN) { log("not connected", "error"); return; }
  studio.ws.send(JSON.stringify(message));
}
studio.send = send;

function options(select, values, labels) {
  select.replaceChildren(...values.map((v, i) => {
    const o = document.createElement("option");
    o.value = v; o.textContent = labels ? labels[i] : v; return o;
  }));
}

function cell(row, text, cls) {
  const td = row.insertCell(); td.textContent = text == null ? "" : text; if (cls) td.className = cls; return td;
}

// The interactive 3D view is opened under the loopback's other name, so that the browser counts
// it as another site and renders it in a process of its own: the page stays responsive while
// the viewer draws (in a browser without a GPU its WebGL is drawn on the CPU, slowly).
function viewHost() {
  const other = { "127.0.0.1": "localhost", "localhost": "127.0.0.1" };
  return other[location.hostname] || location.hostname;
}

// The camera stream: one JPEG per binary message, drawn as it comes; frames shown per second.
const shown = [];
function onFrame(blob) {
  const img = $("view");
  const url = URL.createObjectURL(blob);
  img.onload = () => {
    URL.revokeObjectURL(url);
    const now = performance.now();
    shown.push(now);
    while (shown.length && now - shown[0] > 2000) shown.shift();
    studio.framesShown = (studio.framesShown || 0) + 1;
    studio.fps = shown.length > 1 ? (shown.length - 1) * 1000 / (now - shown[0]) : 0;
    $("fps").textContent = studio.fps ? `${studio.fps.toFixed(0)} frames/s` : "still";
  };
  img.src = url;
}

function onWelcome(w) {
  studio.welcome = w;
  studio.role = w.role;
  $("role").textContent = `tab ${w.tab}: ${w.role === "controller" ? "you control the robot" : "watching"}`;
  if (w.view_port) {
    $("viewer").href = `${location.protocol}//${viewHost()}:${w.view_port}/`;
    $("viewer").hidden = false;
  }
  $("results").hidden = !w.results;
  options($("start"), ["", ...w.non_empty], ["random", ...w.non_empty]);
  options($("imitate-start"), ["", ...w.non_empty], ["every start of the demonstration", ...w.non_empty]);
  options($("camera"), w.cameras);
  options($("save-kind"), w.kinds);
  $("save-kind").value = "transitions";
  options($("method"), w.methods.map((m) => m.id), w.methods.map((m) => `${m.label}: ${m.behaviour}`));
  $("method").value = "4.2.2";
  options($("source"), w.sources, w.sources.map((s) => s === "person" ? "your demonstration" : `the ${s} expert`));
  $("last-key").textContent = String(Math.min(9, w.actions.length));
  const box = $("actions");
  box.replaceChildren(...w.actions.map((a, i) => {
    const b = document.createElement("button");
    b.dataset.action = a; b.textContent = `${i < 9 ? `${i + 1}  ` : ""}${actionName(a)} (${a})`;
    b.addEventListener("click", () => act(a));
    return b;
  }));
  onStatus(w.status);
}

function act(action) {
  // when each press happened and whether the robot was idle: the page's key-to-motion latency
  const idle = !!studio.status && !studio.status.running && !studio.status.queued;
  studio.presses.push({ at: performance.now(), idle });
  send({ type: "act", action });
}

function onStatus(s) {
  studio.status = s;
  $("state").textContent = s.state;
  $("busy").textContent = s.running ? (s.running === "act" ? "moving" : s.running) : "idle";
  $("queue").textContent = s.queued ? `(${s.queued} queued)` : "";
  if (s.camera) $("camera").value = s.camera;
  const demo = $("demo-table").tBodies[0];
  demo.replaceChildren();
  const games = s.demonstration_games || [];
  for (const g of games) {  // one header row per game, then its steps
    const head = demo.insertRow(); head.className = "game"; head.dataset.game = g.game;
    const td = cell(head, `game ${g.game} from ${g.start}${g.open ? " (open)" : ""}: ${g.steps} primitive(s)`);
    td.colSpan = 5;
    s.demonstration.filter((st) => st.game === g.game).forEach((st, i) => {
      const row = demo.insertRow(); row.dataset.game = g.game;
      cell(row, i + 1); cell(row, st.x); cell(row, st.a); cell(row, st.r);
      cell(row, st.fault ? `fault: ${st.fault}` : st.y);
    });
  }
  const steps = s.demonstration.length;
  $("games-summary").textContent = games.length ?
    `${games.length} game(s), ${steps} primitive(s)${s.opened ? `, opened from ${s.opened.path}` : ""}` : "no game yet";
  studio.replayable = !!s.replayable;
  const boxes = $("learnt-methods");
  // a method learnt since the last status is ticked; the others keep the person's choice
  const unticked = new Set([...boxes.querySelectorAll("input:not(:checked)")].map((i) => i.value));
  boxes.replaceChildren(...s.learnt.map((m) => {
    const label = document.createElement("label");
    const input = document.createElement("input");
    input.type = "checkbox"; input.value = m; input.checked = !unticked.has(m);
    label.append(input, ` ${m}`); return label;
  }));
  const control = studio.role === "controller";
  document.querySelectorAll("#panels button:not(.tab)").forEach((b) => { b.disabled = !control; });
  $("replay").disabled = !control || !studio.replayable;
  $("camera").disabled = !control;
}

function onImitationDone(m) {
  studio.imitation = m;
  for (const run of m.runs) {
    const box = [...document.querySelectorAll(".imitation")].reverse()
      .find((d) => d.dataset.method === run.method && d.dataset.start === run.start);
    if (box) box.querySelector(".summary").textContent =
      `${run.cleared ? "cleared" : "not cleared"} in ${run.primitives}; chose your action in ` +
      `${run.same_as_person} of ${run.person_states_visited} states you acted in`;
  }
  $("imitation-words").textContent = m.words;
  const methods = Object.keys(m.methods);
  const table = $("imitation-table");
  const head = table.tHead; head.replaceChildren();
  const hr = head.insertRow();
  cell(hr, "start"); for (const meth of methods) cell(hr, `${meth} (${m.methods[meth].behaviour})`);
  const body = table.tBodies[0]; body.replaceChildren();
  for (const row of m.table) {
    const tr = body.insertRow(); cell(tr, row.start);
    for (const meth of methods) {
      const r = row.runs[meth];
      cell(tr, r ? `${r.actions.join(" ")}: ${r.cleared ? "cleared" : "not cleared"}; yours in ${r.chose_person}/` +
        `${r.person_states}` : "", r ? (r.cleared ? "good" : "bad") : "");
    }
  }
  const tr = body.insertRow(); cell(tr, "tied states");
  for (const meth of methods) {
    const x = m.methods[meth];
    cell(tr, `your action in ${x.copied_tied} of ${x.tied_states}`,
      x.tied_states && x.copied_tied / x.tied_states >= 0.9 ? "good" : "");
  }
}

function onWatched(m) {
  studio.watched = m;
  $("watch-summary").textContent = `states read right: ${m.states_right}/${m.states}, actions: ` +
    `${m.actions_right}/${m.actions} (${m.frames} frames at ${m.fps} fps)`;
  const body = $("watch-table").tBodies[0];
  body.replaceChildren();
  m.rows.forEach((r, i) => {
    const row = body.insertRow();
    cell(row, i); cell(row, r.done_x); cell(row, r.seen_x ?? "unknown", r.seen_x === r.done_x ? "good" : "bad");
    cell(row, r.done_a); cell(row, r.done_a ? (r.seen_a ?? "unknown") : "",
      r.done_a ? (r.seen_a === r.done_a ? "good" : "bad") : "");
  });
  $("watch-film").hidden = !m.frames_kept;
  $("frame-slider").max = String(Math.max(0, m.frames_kept - 1));
  showFrame(0);
}

// The watched film frame by frame: the frame, and what the watcher read there beside what was done.
function showFrame(f) {
  const m = studio.watched;
  if (!m || !m.frames_kept) return;
  f = Math.max(0, Math.min(m.frames_kept - 1, f));
  studio.frame = f;
  $("frame-slider").value = String(f);
  $("watch-frame").src = `/watch/${f}.jpg?film=${m.film}`;
  const [what, k] = m.frame_reading[f];
  const r = m.rows[k] || {};
  $("frame-reading").textContent = what === "action" ?
    `frame ${f}: action ${k + 1} seen ${r.seen_a ?? "unknown"} (done ${r.done_a ?? "-"})` :
    `frame ${f}: state ${k} seen ${r.seen_x ?? "unknown"} (done ${r.done_x ?? "-"})`;
  [...$("watch-table").tBodies[0].rows].forEach((row, i) => row.classList.toggle("current", i === k));
}

function onFiles(m) {
  const names = m.files.map((f) => f.name);
  options($("open-file"), names, m.files.map((f) =>
    `${f.name}: ${f.expert}, ${f.kind}, ${f.games} game(s), ${f.steps} steps${f.recording ? ", recorded" : ""}`));
  log(`${names.length} demonstration file(s) in ${m.out}`);
}

function onLearnt(m) {
  const took = m.uses_demo_as === "nothing" ? "took nothing from it" : `took its ${m.uses_demo_as} from it`;
  $("learnt-summary").textContent =
    `${m.method} (${m.behaviour}) learnt from ${m.source === "person" ? "your demonstration" : `the ${m.source} expert`} ` +
    `(${m.demonstration_steps} steps) and ${took}: ${m.why}. Optimal in ${m.optimal_states} of ${m.states} states ` +
    `(${m.seconds} s).`;
  const body = $("policy-table").tBodies[0];
  body.replaceChildren();
  for (const p of m.policy) {
    const row = body.insertRow();
    cell(row, p.state); cell(row, p.action, p.is_optimal ? "good" : "bad"); cell(row, p.optimal.join(" "));
    cell(row, p.person.join(" "));
  }
}

function imitationBox(method, start) {
  const div = document.createElement("div");
  div.className = "imitation"; div.dataset.method = method; div.dataset.start = start;
  div.innerHTML = `<h3></h3><ol></ol><p class="summary"></p>`;
  div.querySelector("h3").textContent = `${method} from ${start}`;
  $("imitations").append(div);
  return div;
}

function onMessage(event) {
  if (typeof event.data !== "string") { onFrame(event.data); return; }
  const m = JSON.parse(event.data);
  switch (m.type) {
    case "welcome": onWelcome(m); log(`connected as tab ${m.tab} (${m.role})`); break;
    case "status": onStatus(m); break;
    case "role":
      studio.role = m.role; $("role").textContent = `tab ${m.tab}: you control the robot`;
      log("this tab controls the robot now"); if (studio.status) onStatus(studio.status); break;
    case "queued": log(`${m.request}${m.action ? " " + m.action : ""} queued (${m.position})`); break;
    case "refused":
      if (m.request === "act") studio.presses.pop();  // refused at once: the latest press
      log(`refused ${m.request || "message"}: ${m.reason}`, "refused"); break;
    case "error":
      if (m.request === "act" && m.tab === (studio.welcome && studio.welcome.tab)) studio.presses.shift();
      log(`${m.request} failed: ${m.message}`, "error"); break;
    case "new_game": log(`new game ${m.game}: ${m.state}`); $("state").textContent = m.state; break;
    case "primitive_started": {
      if (m.by === "person" && studio.presses.length) {
        const press = studio.presses.shift();
        studio.latencies.push({ ms: performance.now() - press.at, idle: press.idle, server_ms: m.latency_ms });
        $("last-latency").textContent = `started ${Math.round(performance.now() - press.at)} ms after the key`;
      }
      log(`${m.by}: ${m.action} from ${m.state}`); break;
    }
    case "primitive_done": $("state").textContent = m.y; log(`${m.a}: ${m.x} -> ${m.y}`); break;
    case "saved": {
      const li = document.createElement("li");
      li.textContent = `${m.kind}, ${m.steps} steps: `;
      for (const [what, path] of Object.entries(m.files)) {
        const a = document.createElement("a");
        a.href = `/files/${path.split("/").pop()}`; a.textContent = what; a.target = "_blank";
        li.append(a, " ");
      }
      $("saved").append(li); log(`saved ${Object.values(m.files).join(", ")}`); break;
    }
    case "learnt": onLearnt(m); log(`learnt ${m.method}`); break;
    case "imitation_started": studio.current = imitationBox(m.method, m.start); break;
    case "undone": log(`undone: ${m.undone.a} from ${m.undone.x}; the robot is back in ${m.state}`);
      $("state").textContent = m.state; break;
    case "cleared": log(`cleared: ${m.thrown} primitive(s) thrown away; an empty demonstration`); break;
    case "files": onFiles(m); break;
    case "opened":
      $("opened").textContent = `opened ${m.path}: ${m.expert}, ${m.kind}, ${m.games} game(s), ${m.steps} steps` +
        (m.replayable ? "; Replay plays its recording on the table" : "; no recording to replay");
      log(`opened ${m.path}`); break;
    case "replay_started": log(`replaying ${m.primitives} primitives on the table`); break;
    case "replay_step":
      log(`replay ${m.index}: ${m.x} --${m.a}--> ${m.y} (recorded ${m.recorded_y})`,
        m.y === m.recorded_y ? "" : "error");
      $("state").textContent = m.y ?? "?"; break;
    case "replay_done": log(`replay done: ${m.reproduced} of ${m.primitives} primitives reproduced`); break;
    case "camera": log(`camera: ${m.camera}`); $("camera").value = m.camera; break;
    case "imitation_step": {
      const li = document.createElement("li");
      li.textContent = `${m.x} --${m.a}--> ${m.y}`;
      if (studio.current) studio.current.querySelector("ol").append(li);
      $("state").textContent = m.y; break;
    }
    case "imitation_done": onImitationDone(m); log("imitation done"); break;
    case "watched": onWatched(m); log("watched"); break;
    case "progress": log(m.message); break;
    default: log(`(${m.type})`);
  }
}

function connect() {
  const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  studio.ws = ws;
  ws.binaryType = "blob";
  ws.onopen = () => { $("connection").textContent = "connected"; };
  ws.onclose = () => { $("connection").textContent = "disconnected"; log("disconnected", "error"); };
  ws.onmessage = onMessage;
}

function selectedLearnt() {
  return [...$("learnt-methods").querySelectorAll("input:checked")].map((i) => i.value);
}

function wire() {
  document.querySelectorAll(".tab").forEach((t) => t.addEventListener("click", () => {
    document.querySelectorAll(".tab").forEach((u) => u.classList.toggle("active", u === t));
    document.querySelectorAll(".panel").forEach((p) => { p.hidden = p.id !== t.dataset.panel; });
  }));
  $("new-game").onclick = () => send({ type: "new_game", state: $("start").value || null });
  $("save").onclick = () => send({ type: "save", kind: $("save-kind").value, name: $("save-name").value || null,
    video: $("save-video").checked });
  $("learn-button").onclick = () => {
    const method = $("method").value;
    const message = { type: "learn", method, source: $("source").value };
    if (method.startsWith("4.2.2")) {
      message.alpha = Number($("alpha").value);
      if (method === "4.2.2") message.reward = $("reward").value;
    }
    send(message);
  };
  $("imitate-button").onclick = () => send({ type: "imitate", methods: selectedLearnt(),
    start: $("imitate-start").value || null, mode: $("imitate-mode").value });
  $("emulate-vs-imitate").onclick = () => {
    // the emulator, and the imitator with a reward of states and of state-action pairs
    const learnt = new Set(studio.status ? studio.status.learnt : []);
    const methods = ["4.2.1", "4.2.2", "4.2.2:state-action"];
    for (const m of methods) if (!learnt.has(m)) send({ type: "learn", method: m, source: "person" });
    send({ type: "imitate", methods, start: $("imitate-start").value || null, mode: $("imitate-mode").value });
  };
  $("undo").onclick = () => send({ type: "undo" });
  $("clear").onclick = () => {
    const steps = studio.status ? studio.status.demonstration.length : 0;
    if (steps && !window.confirm(`Throw away the demonstration's ${steps} primitive(s)? Saved files are kept.`)) return;
    send({ type: "clear" });
  };
  $("list-files").onclick = () => send({ type: "files" });
  $("open").onclick = () => {
    const steps = studio.status ? studio.status.demonstration.length : 0;
    if (!$("open-file").value) return;
    if (steps && !window.confirm(`Open ${$("open-file").value} in place of the demonstration's ${steps} ` +
      "primitive(s)? Saved files are kept.")) return;
    send({ type: "open", name: $("open-file").value });
  };
  $("replay").onclick = () => send({ type: "replay", mode: $("replay-mode").value });
  $("camera").onchange = () => send({ type: "camera", camera: $("camera").value });
  $("frame-slider").oninput = () => showFrame(Number($("frame-slider").value));
  $("frame-back").onclick = () => showFrame((studio.frame || 0) - 1);
  $("frame-next").onclick = () => showFrame((studio.frame || 0) + 1);
  $("step").onclick = () => send({ type: "step" });
  $("play").onclick = () => send({ type: "play" });
  $("pause").onclick = () => send({ type: "pause" });
  $("watch-button").onclick = () => send({ type: "watch" });
  document.addEventListener("keydown", (e) => {
    if (e.target.closest("input, select, textarea") || !studio.welcome) return;
    const i = Number(e.key) - 1;
    if (Number.isInteger(i) && i >= 0 && i < Math.min(9, studio.welcome.actions.length)) {
      e.preventDefault(); act(studio.welcome.actions[i]);
    }
  });
}

wire();
connect();
