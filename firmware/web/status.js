// SPDX-License-Identifier: Apache-2.0
// The status page: one WebSocket to /rpc speaking the daemon's JSON-RPC 2.0
// (PROTOCOL.md), the same messages a TCP client exchanges.
"use strict";

const RAD_TO_DEG = 180 / Math.PI;
let socket = null;
let nextId = 1;
const pending = new Map();

function $(id) { return document.getElementById(id); }

function show(id, text) { $(id).textContent = text; }

function call(method, params) {
  return new Promise((resolve, reject) => {
    const id = nextId++;
    pending.set(id, { resolve, reject });
    const request = { jsonrpc: "2.0", method, id };
    if (params !== undefined) request.params = params;
    socket.send(JSON.stringify(request));
  });
}

function onMessage(event) {
  const message = JSON.parse(event.data);
  if (message.method === "event.angles") {
    show("hz", (message.params.hz * RAD_TO_DEG).toFixed(4) + "°");
    show("v", (message.params.v * RAD_TO_DEG).toFixed(4) + "°");
  } else if (message.method === "event.state") {
    showState(message.params);
  } else if (message.id !== undefined && pending.has(message.id)) {
    const { resolve, reject } = pending.get(message.id);
    pending.delete(message.id);
    if (message.error) reject(message.error); else resolve(message.result);
  } else if (message.error) {
    show("message", message.error.message);  // e.g. too_many_clients, sent without an id
  }
}

function showState(state) {
  show("state", state.fault ? state.state + ": " + state.fault.message : state.state);
}

async function refreshStatus() {
  const status = await call("system.status");
  showState(status);
  show("control", status.you_control ? "this page" : status.controlled ? "another client" : "nobody");
  $("take").disabled = status.you_control;
  $("release").disabled = !status.you_control;
}

async function start() {
  const info = await call("instrument.info");
  show("instrument", info.model + " " + info.serial + (info.simulated ? " (simulated)" : ""));
  await call("events.subscribe", { topics: ["angles", "state"], rate_hz: 5 });
  $("stop").disabled = false;
  await refreshStatus();
}

function report(error) { show("message", error.message || String(error)); }

async function authenticate(event) {
  event.preventDefault();
  try {
    await call("system.auth", { token: $("token").value });
    $("auth").hidden = true;
    show("message", "");
    await start();
  } catch (error) { report(error); }
}

function connect() {
  socket = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/rpc");
  socket.onmessage = onMessage;
  socket.onopen = async () => {
    $("connection").textContent = "connected";
    $("connection").className = "good";
    try {
      await start();
    } catch (error) {
      if (error.data && error.data.code === "unauthorized") $("auth").hidden = false; else report(error);
    }
  };
  socket.onclose = (event) => {
    $("connection").textContent = "not connected (close code " + event.code + "); reload to retry";
    $("connection").className = "bad";
    for (const id of ["take", "release", "stop"]) $(id).disabled = true;
  };
}

$("auth").addEventListener("submit", authenticate);
$("take").addEventListener("click", () => call("control.acquire").then(refreshStatus, report));
$("release").addEventListener("click", () => call("control.release").then(refreshStatus, report));
$("stop").addEventListener("click", () => call("instrument.stop").catch(report));
connect();
