// dexnet grasp planning page: fills the policy list from /health, posts the form to /plan,
// draws the depth preview with the top grasps (best in red) and lists their q values.
"use strict";

const $ = (id) => document.getElementById(id);

function setStatus(text, isError) {
  const status = $("status");
  status.textContent = text;
  status.className = isError ? "error" : "";
}

async function loadOptions() {
  const response = await fetch("health");
  const health = await response.json();
  const policy = $("policy");
  for (const item of health.policies) {
    const option = new Option(item.name + (item.available ? "" : " (needs a model)"), item.name);
    option.disabled = !item.available;
    option.title = item.description;
    policy.add(option);
  }
  policy.value = health.default_policy;
  const model = $("model");
  model.add(new Option("(default)", ""));
  for (const [name, gripper] of Object.entries(health.models)) {
    model.add(new Option(`${name} (${gripper})`, name));
  }
  const help = () => {
    const item = health.policies.find((p) => p.name === policy.value);
    $("policy-help").textContent = item ? item.description : "";
  };
  policy.addEventListener("change", help);
  help();
}

function segment(grasp) {
  const [u, v] = grasp.center_px;
  if (grasp.type === "parallel_jaw") {
    const dx = 0.5 * grasp.width * Math.cos(grasp.angle);
    const dy = 0.5 * grasp.width * Math.sin(grasp.angle);
    return [[u - dx, v - dy], [u + dx, v + dy]];
  }
  const reach = 12 * Math.max(Math.sin(grasp.approach_angle), 0.2);
  return [[u, v], [u + reach * Math.cos(grasp.angle), v + reach * Math.sin(grasp.angle)]];
}

function drawPlan(plan) {
  const canvas = $("canvas");
  const context = canvas.getContext("2d");
  return new Promise((resolve, reject) => {
    const image = new Image();
    image.onload = () => {
      canvas.width = plan.image.width;
      canvas.height = plan.image.height;
      context.drawImage(image, 0, 0);
      const actions = plan.top_k.length ? plan.top_k : [plan];
      actions.slice().reverse().forEach((action, reversedIndex) => {
        const best = reversedIndex === actions.length - 1;
        const color = best ? "#ff1a1a" : "#ffa500";
        const [[x0, y0], [x1, y1]] = segment(action.grasp);
        context.strokeStyle = color;
        context.fillStyle = color;
        context.lineWidth = best ? 4 : 2;
        context.beginPath();
        context.moveTo(x0, y0);
        context.lineTo(x1, y1);
        context.stroke();
        const [u, v] = action.grasp.center_px;
        context.beginPath();
        context.arc(u, v, best ? 4 : 3, 0, 2 * Math.PI);
        context.fill();
        if (action.q !== null) {
          context.font = "bold 13px sans-serif";
          context.fillText(action.q.toFixed(2), u + 7, v - 7);
        }
      });
      canvas.dataset.grasps = String(actions.length);
      resolve();
    };
    image.onerror = () => reject(new Error("could not show the depth preview"));
    image.src = plan.preview_png;
  });
}

function listPlan(plan) {
  const body = $("results").querySelector("tbody");
  body.replaceChildren();
  const actions = plan.top_k.length ? plan.top_k : [plan];
  actions.forEach((action, index) => {
    const row = body.insertRow();
    if (index === 0) row.className = "best";
    const g = action.grasp;
    const cells = [index + 1, action.q === null ? "n/a" : action.q.toFixed(3), action.gripper,
      `${g.center_px[0].toFixed(1)}, ${g.center_px[1].toFixed(1)}`,
      (g.angle * 180 / Math.PI).toFixed(1), g.depth.toFixed(3)];
    for (const value of cells) row.insertCell().textContent = String(value);
  });
  $("results").hidden = false;
}

async function submitPlan(event) {
  event.preventDefault();
  const form = new FormData($("plan-form"));
  for (const [key, value] of Array.from(form.entries())) {
    const emptyFile = value instanceof File && value.size === 0 && value.name === "";
    if (value === "" || emptyFile) form.delete(key);
  }
  form.set("preview", "1");
  $("plan-button").disabled = true;
  setStatus("planning…", false);
  try {
    const response = await fetch("plan", { method: "POST", body: form });
    const plan = await response.json();
    if (!response.ok) throw new Error(plan.error || `HTTP ${response.status}`);
    await drawPlan(plan);
    listPlan(plan);
    const q = plan.q === null ? "n/a" : plan.q.toFixed(3);
    const declined = plan.declined ? " — DECLINED (q below the threshold)" : "";
    setStatus(`${plan.policy}: ${plan.top_k.length} grasps, best q ${q}, ` +
      `${(plan.timing.total * 1000).toFixed(0)} ms${declined}`, false);
  } catch (error) {
    setStatus(`error: ${error.message}`, true);
  } finally {
    $("plan-button").disabled = false;
  }
}

$("plan-form").addEventListener("submit", submitPlan);
loadOptions().catch((error) => setStatus(`error: ${error.message}`, true));
