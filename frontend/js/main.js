// The dashboard: wires the form, the runs list, the selected run's live view
// (event stream → charts, updated in place), compare and downloads.

import { api, ApiError, setTokenAsker, downloadRunFile, listOf } from './api.js';
import { followRun, TERMINAL } from './events.js';
import { RunForm } from './form.js';
import { RunList, progressFraction, progressDetail, formatTime } from './runs.js';
import { SweepPanel } from './sweeps.js';
import { renderSummary } from './summary.js';
import { el, clear } from './dom.js';
import { CurveStore, parseCsv, toNumber } from './lib/curves.js';
import { toOriginalUnits } from './lib/gaussian.js';
import { describeConfig } from './lib/config.js';
import { loadChart } from './charts/base.js';
import { ModelChart } from './charts/model.js';
import { GatesChart } from './charts/gates.js';
import { PredictedChart } from './charts/predicted.js';
import { LikelihoodChart } from './charts/ll.js';
import { RmseChart } from './charts/rmse.js';
import { SizeChart } from './charts/size.js';
import { RetentionChart } from './charts/retention.js';
import { CompareChart } from './charts/compare.js';

const $ = (id) => document.getElementById(id);
const RUNS_POLL_MS = 2000;
const PREDICT_EVERY_MS = 1500;

const state = {
  runs: [], // the runs outside any sweep
  sweeps: [],
  presets: [],
  datasets: [],
  charts: null, // created once Chart.js has loaded
  compareCharts: null,
  view: null, // the selected run's view (see openRun)
  compareIds: [],
};

// ------------------------------------------------------------------ notices

function notify(text, kind = 'error') {
  const notice = $('notice');
  $('notice-text').textContent = text;
  notice.className = `notice ${kind}`;
  notice.hidden = !text;
  clearTimeout(notify.timer);
  if (text && kind !== 'error') notify.timer = setTimeout(() => { notice.hidden = true; }, 3500);
}

const plural = (n, word) => `${n} ${n === 1 ? word : `${word}s`}`;

function setServerStatus(text, ok) {
  const s = $('server-status');
  s.textContent = text;
  s.classList.toggle('down', !ok);
}

// ------------------------------------------------------------------ token dialog

// After the user dismisses the dialog, requests that need a token fail quietly until
// the "Enter access token" button in the top bar is used (no dialog every poll).
let tokenDeclined = false;

function askTokenWithDialog(rejected) {
  if (tokenDeclined) return Promise.resolve(null);
  const dialog = $('token-dialog');
  const input = $('token-input');
  $('token-text').textContent = rejected
    ? 'The server did not accept that token. Enter it again; it is kept for this tab only.'
    : 'This server was started with --token. Enter it to continue; it is kept for this tab only.';
  input.value = '';
  return new Promise((resolve) => {
    const done = () => {
      dialog.removeEventListener('close', done);
      const token = dialog.returnValue === 'ok' && input.value ? input.value : null;
      tokenDeclined = !token;
      $('token-button').hidden = Boolean(token);
      resolve(token);
    };
    dialog.addEventListener('close', done);
    dialog.returnValue = '';
    dialog.showModal();
    input.focus();
  });
}

// ------------------------------------------------------------------ charts

async function setUpCharts() {
  try {
    const Chart = await loadChart();
    state.charts = {
      model: new ModelChart($('chart-model'), Chart),
      gates: new GatesChart($('chart-gates'), Chart),
      predicted: new PredictedChart($('chart-predicted'), Chart),
      ll: new LikelihoodChart($('chart-ll'), Chart),
      rmse: new RmseChart($('chart-rmse'), Chart),
      size: new SizeChart($('chart-size'), Chart),
      retention: new RetentionChart($('chart-retention'), Chart),
    };
    state.compareCharts = {
      ll: new CompareChart($('compare-ll'), Chart, 'll', 'test log likelihood'),
      rmse: new CompareChart($('compare-rmse'), Chart, 'rmse', 'test RMSE'),
    };
    if (state.view) renderAll(state.view);
    else renderEmptyCharts();
  } catch (error) {
    notify('Charts are unavailable: frontend/vendor/chart.umd.js is missing. Run `npm ci && npm run vendor` in frontend/ and rebuild.');
    console.warn('wsmoe: Chart.js did not load', error);
  }
}

function renderEmptyCharts() {
  const c = state.charts;
  if (!c) return;
  const empty = new CurveStore();
  c.model.update(null, { dims: [0, 1], output: 0 });
  c.gates.update(null, { dims: [0, 1] });
  c.predicted.update([], []);
  c.ll.update(empty, 0);
  c.rmse.update(empty, 0);
  c.size.update(empty, 0);
  c.retention.update(null, 0, {});
}

// ------------------------------------------------------------------ runs list

const runList = new RunList($('run-list'), {
  onSelect: (id) => openRun(id),
  onCompareChange: (ids) => {
    state.compareIds = ids;
    $('compare-button').disabled = ids.length < 2;
    $('compare-hint').textContent = ids.length < 2 ? 'Tick two or more runs to compare them' : `${ids.length} runs ticked`;
  },
  onCancel: (id) => cancel(() => api.cancelRun(id), `Run #${id}`),
  onRetry: async (id) => {
    try {
      const result = await api.retryRun(id);
      await refreshRuns();
      if (result?.id !== undefined) openRun(result.id);
    } catch (error) {
      notify(`Retry run #${id}: ${error.message}`);
    }
  },
  onDelete: (id) => confirmTwice(runList.rows.get(id)?.remove, () => {
    // Stop following it first: its stream ends with the deletion.
    if (state.view?.id === id) closeRun();
    return api.deleteRun(id).then(() => notify(`Run #${id} deleted.`, 'info'));
  }, `Delete run #${id}`),
  onSelectSweep: (id) => openSweep(id),
  onToggleSweep: (id, open) => { if (open) loadSweepCells(id); },
  onCancelSweep: (id) => cancel(() => api.cancelSweep(id), `Sweep #${id}`),
  onDeleteSweep: (id) => confirmTwice(runList.rows.get(`sweep-${id}`)?.remove, () => {
    if (sweepPanel.id === id) sweepPanel.close();
    if (state.view?.run?.sweep?.id === id) closeRun();
    return api.deleteSweep(id).then(() => notify(`Sweep #${id} deleted.`, 'info'));
  }, `Delete sweep #${id}`),
});

/** Cancels a run or a sweep through `request`, saying so. */
async function cancel(request, what) {
  try {
    await request();
    notify(`${what} cancelled.`, 'info');
  } catch (error) {
    notify(`Cancel ${what.toLowerCase()}: ${error.message}`);
  }
  refreshRuns();
}

/** Deleting asks for a second click on the same button (no blocking confirm()), then runs `action`. */
function confirmTwice(button, action, what) {
  if (!button) return;
  if (button.dataset.confirm !== '1') {
    button.dataset.confirm = '1';
    button.textContent = 'Really delete?';
    setTimeout(() => {
      button.dataset.confirm = '';
      button.textContent = 'Delete';
    }, 4000);
    return;
  }
  button.disabled = true;
  action().catch((error) => notify(`${what}: ${error.message}`))
    .finally(() => { button.disabled = false; refreshRuns(); });
}

const sweepPanel = new SweepPanel({ onOpenRun: (run) => openRun(run), onEnded: () => refreshRuns(), notify });

function openSweep(id) {
  runList.setSelectedSweep(id);
  sweepPanel.open(id);
}

/** The cells of an unfolded sweep in the runs list. */
async function loadSweepCells(id) {
  try {
    runList.setSweepCells(id, await api.sweep(id));
  } catch (error) {
    notify(`Sweep #${id}: ${error.message}`);
  }
}

let runsTimer = null;
async function refreshRuns() {
  clearTimeout(runsTimer);
  try {
    const [runs, sweeps] = await Promise.all([api.runs({ limit: 100, sweep: 'none' }), api.sweeps({ limit: 50 })]);
    state.runs = runs;
    state.sweeps = sweeps;
    runList.update(runs, sweeps);
    for (const id of runList.openSweeps()) loadSweepCells(id);
    form.setFinishedRuns(runs.filter((r) => r.status === 'finished'));
    const count = (status) => runs.filter((r) => r.status === status).length
      + sweeps.reduce((n, s) => n + (s.progress?.[status] ?? 0), 0);
    setServerStatus(`${count('running')} running · ${count('queued')} queued`, true);
    // Keep the selected run's header in step when it is not streaming (e.g. queued behind another run).
    const v = state.view;
    if (v) {
      const fresh = runs.find((r) => r.id === v.id);
      if (fresh && v.mode !== 'stream') mergeRun(v, fresh);
    }
  } catch (error) {
    if (error instanceof ApiError && error.status === 401) {
      setServerStatus('needs a token', false);
      return; // no polling without a token; the top bar's button starts again
    }
    setServerStatus('server unreachable', false);
  }
  runsTimer = setTimeout(refreshRuns, RUNS_POLL_MS);
}

// ------------------------------------------------------------------ the form

const form = new RunForm($('run-form'), {
  onSubmitted: async (id) => {
    notify(`Run #${id} started.`, 'info');
    await refreshRuns();
    if (id !== undefined) openRun(id);
  },
  onSweepSubmitted: async (id, cells) => {
    notify(`Sweep #${id} started: ${plural(cells, 'cell')}.`, 'info');
    await refreshRuns();
    if (id !== undefined) openSweep(id);
  },
  onDatasetChange: (name) => loadColumns(name),
  onUploaded: async () => {
    await loadDatasets();
  },
});

async function loadDatasets() {
  try {
    state.datasets = await api.datasets();
    form.setDatasets(state.datasets);
  } catch (error) {
    notify(`Datasets: ${error.message}`);
  }
}

/** The input names of a dataset for the split column menu, from GET /api/datasets (its columns but the outputs). */
function loadColumns(name) {
  const d = state.datasets.find((x) => x.name === name);
  const columns = Array.isArray(d?.columns) ? d.columns : null;
  const outputs = Number.isInteger(d?.outputs) ? d.outputs : 1;
  form.setColumns(columns && columns.length > outputs ? columns.slice(0, columns.length - outputs) : null);
}

// ------------------------------------------------------------------ dataset points

const datasetCache = new Map();

/**
 * The points of a dataset as the charts use them:
 * {train: {inputs, targets}, test: {inputs, targets}, inputNames, outputNames}.
 * Accepts {train: {inputs, targets}, test, input_names, output_names} and a few near variants.
 */
function datasetPoints(name, seed) {
  const key = `${name}@${seed}`;
  if (!datasetCache.has(key)) {
    const promise = api.dataset(name, seed).then(shapeDataset);
    promise.catch(() => datasetCache.delete(key));
    datasetCache.set(key, promise);
  }
  return datasetCache.get(key);
}

function shapeDataset(body) {
  const part = (p) => {
    if (!p) return { inputs: [], targets: [] };
    const inputs = p.inputs ?? p.x ?? p.X ?? [];
    const targets = p.targets ?? p.y ?? p.Y ?? p.outputs ?? [];
    const rows = (m) => m.map((r) => (Array.isArray(r) ? r.map(toNumber) : [toNumber(r)]));
    return { inputs: rows(inputs), targets: rows(targets) };
  };
  const train = part(body?.train ?? body);
  const test = part(body?.test);
  const D = train.inputs[0]?.length ?? test.inputs[0]?.length ?? 1;
  const M = train.targets[0]?.length ?? test.targets[0]?.length ?? 1;
  const inputNames = body?.input_names ?? body?.inputs_names ?? Array.from({ length: D }, (_, i) => (D === 1 ? 'x' : `x${i}`));
  const outputNames = body?.output_names ?? Array.from({ length: M }, (_, i) => (M === 1 ? 'y' : `y${i}`));
  return { train, test: test.inputs.length ? test : train, inputNames, outputNames };
}

function datasetName(config) {
  const d = config?.dataset ?? 'sine';
  return typeof d === 'string' ? d : d.name ?? d.path ?? 'sine';
}

// ------------------------------------------------------------------ the selected run

function closeRun() {
  const v = state.view;
  if (v) {
    v.follower?.stop();
    v.closed = true;
    v.controller.abort(); // its requests in flight end quietly
    clearTimeout(v.timer);
    clearTimeout(v.predicted.timer);
  }
  state.view = null;
  runList.setSelected(null);
  $('run-title').textContent = 'No run selected';
  $('run-sub').textContent = 'Start a run from the form, or pick one from the list.';
  $('run-status').hidden = true;
  $('run-live').hidden = true;
  $('run-progress-wrap').hidden = true;
  $('run-controls').hidden = true;
  $('run-error').hidden = true;
  renderSummary($('summary-table'), []);
  $('summary-table').closest('.table-wrap').hidden = true;
  renderEmptyCharts();
}

async function openRun(id) {
  if (state.view?.id === id) return;
  closeRun();
  const v = {
    id,
    run: null,
    store: new CurveStore(),
    models: new Map(), // trial → model.json document (as sent)
    trial: 0,
    dims: [0, 1],
    output: 0,
    data: null, // dataset points for the selected trial's seed
    retention: null,
    predicted: { trial: -1, at: 0, busy: false, actual: [], predicted: [], version: -1 },
    follower: null,
    mode: 'loading',
    closed: false,
    dirty: new Set(),
    timer: null,
    controller: new AbortController(),
  };
  v.signal = v.controller.signal;
  state.view = v;
  runList.setSelected(id);
  $('run-title').textContent = `Run #${id}`;
  $('run-sub').textContent = 'Loading…';
  try {
    v.run = await api.run(id, { signal: v.signal });
  } catch (error) {
    if (v.closed) return;
    $('run-sub').textContent = `Could not load run #${id}: ${error.message}`;
    return;
  }
  if (v.closed) return;
  renderHeader(v);
  setUpTrialSelect(v);
  renderSummaryFor(v);
  loadTrialData(v);
  if (TERMINAL.has(v.run.status)) {
    // An ended run: its stored points, page by page.
    try {
      await catchUpCurves(v);
    } catch (error) {
      console.warn('wsmoe: curves', error);
    }
    if (v.closed) return;
    markDirty(v, 'curves');
    v.mode = 'ended';
    await onRunEnded(v);
  } else {
    // The event stream replays the stored points (after Last-Event-ID, none yet) and goes on live.
    startFollowing(v);
  }
}

async function catchUpCurves(v) {
  for (let guard = 0; guard < 1000; guard++) {
    const { points, more } = await api.curves(v.id, Math.max(0, v.store.lastSeq), { signal: v.signal });
    if (v.closed) return;
    const added = v.store.add(points);
    if (!more || added === 0) return;
  }
}

function startFollowing(v) {
  v.follower = followRun(v.id, {
    curve: (point) => {
      if (v.store.add([point]) > 0) markDirty(v, 'curves');
    },
    progress: (progress) => {
      v.run.progress = progress;
      // Progress means it runs, even if its `status` event is still to come.
      if (v.run.status === 'queued' && (progress?.fraction > 0 || progress?.trials?.length > 0)) v.run.status = 'running';
      renderHeader(v);
      updateListRow(v);
    },
    status: (s) => {
      if (!s?.status) return;
      const changed = s.status !== v.run.status;
      v.run.status = s.status;
      if (s.error) v.run.error = s.error;
      if (changed) {
        renderHeader(v);
        updateListRow(v);
      }
    },
    model: (event) => {
      if (!event || event.trial === undefined || !event.model) return;
      v.models.set(event.trial, event.model);
      if (event.trial === v.trial) markDirty(v, 'model');
    },
    poll: () => {
      // Polling mode: the live model comes from GET /model.
      if (canFetchModel(v)) fetchModel(v, v.trial);
    },
    mode: (mode) => {
      v.mode = mode;
      renderHeader(v);
      if (mode === 'ended') onRunEnded(v);
    },
    error: (error) => console.warn('wsmoe: event stream', error),
  }, { after: Math.max(0, v.store.lastSeq) });
}

async function onRunEnded(v) {
  if (v.closed || v.ended) return;
  v.ended = true;
  try {
    v.run = await api.run(v.id, { signal: v.signal });
  } catch (error) {
    if (!v.closed) console.warn('wsmoe: run', error);
  }
  if (v.closed) return;
  await catchUpCurves(v).catch(() => {});
  renderHeader(v);
  updateListRow(v);
  renderSummaryFor(v);
  markDirty(v, 'curves');
  // Only a finished run keeps its models (a failed or cancelled one shows the last live model it sent).
  if (v.run.status === 'finished') {
    await fetchModel(v, v.trial);
    loadRetention(v);
  }
  refreshRuns();
}

/** GET /model answers for a finished run, and for a running one once the trial has curve points. */
function canFetchModel(v) {
  if (v.run?.status === 'finished') return true;
  return v.run?.status === 'running' && v.store.points(v.trial).length > 0;
}

async function fetchModel(v, trial) {
  if (v.fetchingModel) return;
  v.fetchingModel = true;
  try {
    const body = await api.model(v.id, trial, { signal: v.signal });
    if (v.closed) return;
    const model = body?.model && body.gates === undefined ? body.model : body;
    if (model?.gates) {
      v.models.set(trial, model);
      if (trial === v.trial) markDirty(v, 'model');
    }
  } catch (error) {
    if (!v.closed && !(error instanceof ApiError && (error.status === 404 || error.status === 409))) console.warn('wsmoe: model', error);
  } finally {
    v.fetchingModel = false;
  }
}

async function loadRetention(v) {
  try {
    const text = await api.file(v.id, 'retention.csv', { signal: v.signal });
    if (v.closed) return;
    v.retention = parseCsv(text).rows;
  } catch (error) {
    if (v.closed) return;
    v.retention = [];
    console.warn('wsmoe: retention', error);
  }
  markDirty(v, 'retention');
}

async function loadTrialData(v) {
  const config = v.run.config ?? {};
  const name = datasetName(config);
  const seed = (config.seed ?? 1) + v.trial;
  const trial = v.trial;
  try {
    const data = await datasetPoints(name, seed);
    if (v.closed || v.trial !== trial) return;
    v.data = data;
    setUpViewControls(v);
    markDirty(v, 'model');
  } catch (error) {
    if (!v.closed) console.warn('wsmoe: dataset points', error);
  }
}

function setUpTrialSelect(v) {
  const select = $('trial-select');
  clear(select);
  const trials = v.run.config?.trials ?? 1;
  const seed = v.run.config?.seed ?? 1;
  for (let t = 0; t < trials; t++) select.append(el('option', { value: String(t) }, `${t} (seed ${seed + t})`));
  select.value = String(v.trial);
  $('run-controls').hidden = false;
}

function setUpViewControls(v) {
  const { inputNames, outputNames } = v.data;
  const D = inputNames.length;
  const M = outputNames.length;
  $('dims-control').hidden = D < 2;
  $('output-control').hidden = M < 2;
  if (D >= 2) {
    for (const [id, k] of [['dim-x', 0], ['dim-y', 1]]) {
      const select = $(id);
      clear(select);
      inputNames.forEach((n, i) => select.append(el('option', { value: String(i) }, `${i}: ${n}`)));
      select.value = String(v.dims[k] < D ? v.dims[k] : k);
    }
    v.dims = [Number($('dim-x').value), Number($('dim-y').value)];
  }
  if (M >= 2) {
    const select = $('output-select');
    clear(select);
    outputNames.forEach((n, i) => select.append(el('option', { value: String(i) }, n)));
    select.value = String(Math.min(v.output, M - 1));
  }
  $('model-caption').textContent = D === 1 ? 'Experts and prediction' : `Inputs and gates (1σ solid, 2σ dashed)`;
  $('model-note').hidden = D !== 1;
  $('model-note-nd').hidden = D === 1;
}

function mergeRun(v, fresh) {
  if (!v.run) return;
  const statusChanged = fresh.status !== v.run.status;
  v.run = { ...v.run, ...fresh };
  renderHeader(v);
  // The stream reports the end itself; this catches it when the view is between streams.
  if (statusChanged && TERMINAL.has(fresh.status) && v.mode !== 'loading') onRunEnded(v);
}

function updateListRow(v) {
  const i = state.runs.findIndex((r) => r.id === v.id);
  if (i >= 0) {
    state.runs[i] = { ...state.runs[i], status: v.run.status, progress: v.run.progress, error: v.run.error };
    runList.update(state.runs);
  }
}

function renderHeader(v) {
  const run = v.run;
  if (!run) return;
  $('run-title').textContent = `Run #${run.id}`;
  const times = [run.created ? `created ${formatTime(run.created)}` : '', run.started ? `started ${formatTime(run.started)}` : '',
    run.finished ? `ended ${formatTime(run.finished)}` : ''].filter(Boolean).join(' · ');
  const trials = run.config?.trials;
  $('run-sub').textContent = [describeConfig(run.config), trials === 1 ? '1 trial' : `${trials ?? '?'} trials`, times].filter(Boolean).join(' · ');
  const badge = $('run-status');
  badge.hidden = false;
  badge.textContent = run.status;
  badge.className = `badge status-${run.status}`;
  const live = $('run-live');
  live.hidden = !(v.mode === 'stream' || v.mode === 'polling');
  live.textContent = v.mode === 'stream' ? 'live' : 'polling';
  live.className = `live ${v.mode}`;
  const fraction = progressFraction(run);
  $('run-progress-wrap').hidden = false;
  const bar = $('run-progress');
  bar.querySelector('.bar').style.width = `${fraction * 100}%`;
  bar.setAttribute('aria-valuenow', String(Math.round(fraction * 100)));
  bar.dataset.fraction = String(fraction);
  $('run-progress-text').textContent = `${Math.round(fraction * 100)}%${run.status === 'running' && progressDetail(run) ? ` · ${progressDetail(run)}` : ''}`;
  const error = $('run-error');
  error.hidden = !(run.status === 'failed' && run.error);
  error.textContent = run.error ? `Failed: ${run.error}` : '';
  const finished = run.status === 'finished';
  for (const button of document.querySelectorAll('.downloads button')) {
    button.disabled = !finished;
    button.title = finished ? `Download ${button.dataset.file}` : 'Available when the run has finished';
  }
}

function presetFor(config) {
  // A preset matches when every key it sets has the same value in the run's (resolved) config.
  const matches = (partial, full) => Object.entries(partial).every(([k, value]) => {
    const other = full?.[k];
    if (value && typeof value === 'object') return typeof other === 'object' ? matches(value, other) : k === 'dataset' && value.name === other;
    if (k === 'dataset' && other && typeof other === 'object') return other.name === value;
    return other === value;
  });
  const candidates = state.presets.filter((p) => p.config && matches(p.config, config));
  // The most specific preset (most keys) wins.
  const size = (o) => Object.values(o).reduce((n, x) => n + (x && typeof x === 'object' ? size(x) : 1), 0);
  candidates.sort((a, b) => size(b.config) - size(a.config));
  return candidates[0] ?? null;
}

function summaryRow(run) {
  const preset = presetFor(run.config);
  const published = preset?.published ?? preset?.thesis ?? null;
  return {
    runId: run.id,
    label: `#${run.id} ${describeConfig(run.config)}`,
    sublabel: preset ? preset.title : '',
    summary: run.summary,
    trials: run.config?.trials,
    published,
    publishedLabel: preset ? `Table ${preset.table}` : '',
  };
}

function renderSummaryFor(v) {
  const run = v.run;
  const row = run.summary ? summaryRow(run) : null;
  renderSummary($('summary-table'), row ? [row] : [], {
    caption: row ? `Summary over ${plural(run.summary.trials ?? run.config?.trials, 'trial')} on the test set${row.published ? '; beneath, the thesis’ figures as printed (in Tables 6.1–6.4 its “RMSE” behaves like an MSE)' : ''}` : '',
  });
  $('summary-table').closest('.table-wrap').hidden = !row;
}

// ------------------------------------------------------------------ rendering (throttled)

function markDirty(v, part) {
  v.dirty.add(part);
  if (v.timer) return;
  v.timer = setTimeout(() => {
    v.timer = null;
    if (v.closed) return;
    const dirty = new Set(v.dirty);
    v.dirty.clear();
    render(v, dirty);
  }, 120);
}

function renderAll(v) {
  render(v, new Set(['curves', 'model', 'retention', 'predicted']));
}

function render(v, dirty) {
  const c = state.charts;
  if (!c) return;
  if (dirty.has('curves')) {
    c.ll.update(v.store, v.trial);
    c.rmse.update(v.store, v.trial, { logScale: $('rmse-log').checked });
    c.size.update(v.store, v.trial);
    // A trial with points but no model yet (polling, or a finished run): fetch it.
    if (!v.models.has(v.trial) && canFetchModel(v)) fetchModel(v, v.trial);
  }
  if (dirty.has('model')) {
    const raw = v.models.get(v.trial) ?? null;
    const model = raw ? toOriginalUnits(raw) : null;
    const view = { train: v.data?.train, names: v.data ? { inputs: v.data.inputNames, outputs: v.data.outputNames } : undefined, dims: v.dims, output: v.output };
    c.model.update(model, view);
    c.gates.update(model, { ...view, range: c.model.range, logScale: $('gates-log').checked });
    if (raw) requestPrediction(v);
  }
  if (dirty.has('predicted') || dirty.has('model')) {
    const p = v.predicted;
    const name = v.data?.outputNames?.[v.output] ?? 'y';
    if (p.trial === v.trial) c.predicted.update(p.actual, p.predicted, name);
    else c.predicted.update([], [], name);
  }
  if (dirty.has('retention')) c.retention.update(v.retention, v.trial, { status: v.run?.status });
}

/** Predicted against actual via POST /predict on the test points, at most every PREDICT_EVERY_MS. */
function requestPrediction(v) {
  const p = v.predicted;
  if (v.closed || !v.data || p.busy) return;
  const now = Date.now();
  const finalModel = TERMINAL.has(v.run?.status);
  const version = v.models.get(v.trial);
  if (p.trial === v.trial && p.version === version) return;
  if (!finalModel && p.trial === v.trial && now - p.at < PREDICT_EVERY_MS) {
    clearTimeout(p.timer);
    p.timer = setTimeout(() => requestPrediction(v), PREDICT_EVERY_MS - (now - p.at));
    return;
  }
  const trial = v.trial;
  const test = v.data.test;
  const limit = 2000;
  const step = Math.max(1, Math.ceil(test.inputs.length / limit));
  const idx = [];
  for (let n = 0; n < test.inputs.length; n += step) idx.push(n);
  if (idx.length === 0) return;
  p.busy = true;
  p.at = now;
  api.predict(v.id, trial, idx.map((n) => test.inputs[n]), { signal: v.signal }).then((body) => {
    if (v.closed || v.trial !== trial) return;
    const y = listOf(body, 'y', 'predictions');
    p.trial = trial;
    p.version = version;
    p.actual = idx.map((n) => test.targets[n]?.[v.output]);
    p.predicted = y.map((row) => (Array.isArray(row) ? row[v.output] : row));
    markDirty(v, 'predicted');
  }).catch((error) => {
    if (!v.closed && !(error instanceof ApiError && (error.status === 404 || error.status === 409))) console.warn('wsmoe: predict', error);
  }).finally(() => {
    p.busy = false;
  });
}

// ------------------------------------------------------------------ view controls

$('trial-select').addEventListener('change', () => {
  const v = state.view;
  if (!v) return;
  v.trial = Number($('trial-select').value);
  v.data = null;
  v.predicted.trial = -1;
  loadTrialData(v);
  if (!v.models.has(v.trial) && canFetchModel(v)) fetchModel(v, v.trial);
  markDirty(v, 'curves');
  markDirty(v, 'model');
  markDirty(v, 'retention');
});
for (const id of ['dim-x', 'dim-y']) {
  $(id).addEventListener('change', () => {
    const v = state.view;
    if (!v) return;
    v.dims = [Number($('dim-x').value), Number($('dim-y').value)];
    markDirty(v, 'model');
  });
}
$('output-select').addEventListener('change', () => {
  const v = state.view;
  if (!v) return;
  v.output = Number($('output-select').value);
  v.predicted.trial = -1;
  markDirty(v, 'model');
});
$('rmse-log').addEventListener('change', () => state.view && markDirty(state.view, 'curves'));
$('gates-log').addEventListener('change', () => state.view && markDirty(state.view, 'model'));

document.querySelector('.downloads').addEventListener('click', async (event) => {
  const button = event.target.closest('button[data-file]');
  const v = state.view;
  if (!button || !v) return;
  button.disabled = true;
  try {
    await downloadRunFile(v.id, button.dataset.file);
  } catch (error) {
    notify(`Download ${button.dataset.file}: ${error.message}`);
  } finally {
    button.disabled = false;
  }
});

$('refresh-runs').addEventListener('click', () => refreshRuns());
$('token-button').addEventListener('click', async () => {
  tokenDeclined = false;
  await loadStartData();
});
$('notice-close').addEventListener('click', () => { $('notice').hidden = true; });

// ------------------------------------------------------------------ compare

$('compare-button').addEventListener('click', () => openCompare(runList.comparedIds()));
$('compare-close').addEventListener('click', () => {
  $('compare-view').hidden = true;
});
$('compare-trial').addEventListener('change', () => renderCompare());

const compareState = { runs: [] };

async function openCompare(ids) {
  if (ids.length < 2) return;
  const section = $('compare-view');
  section.hidden = false;
  section.scrollIntoView({ block: 'start' });
  try {
    compareState.runs = await Promise.all(ids.map(async (id) => {
      const run = await api.run(id);
      const store = new CurveStore();
      for (let guard = 0; guard < 1000; guard++) {
        const { points, more } = await api.curves(id, Math.max(0, store.lastSeq));
        if (store.add(points) === 0 || !more) break;
      }
      return { id, run, store };
    }));
  } catch (error) {
    notify(`Compare: ${error.message}`);
    return;
  }
  const minTrials = Math.min(...compareState.runs.map((r) => r.run.config?.trials ?? 1));
  const select = $('compare-trial');
  const current = Number(select.value) || 0;
  clear(select);
  for (let t = 0; t < minTrials; t++) select.append(el('option', { value: String(t) }, String(t)));
  select.value = String(Math.min(current, minTrials - 1));
  renderCompare();
}

function renderCompare() {
  const trial = Number($('compare-trial').value) || 0;
  const runs = compareState.runs;
  renderSummary($('compare-table'), runs.map((r) => summaryRow(r.run)), { caption: `${runs.length} runs; curves of trial ${trial}` });
  const cc = state.compareCharts;
  if (!cc) return;
  const series = runs.map((r) => ({ id: r.id, label: `#${r.id} ${describeConfig(r.run.config)}`, store: r.store, trial }));
  cc.ll.update(series);
  cc.rmse.update(series);
}

// ------------------------------------------------------------------ start-up

async function start() {
  setTokenAsker(askTokenWithDialog);
  closeRun();
  setUpCharts();
  api.health().then((h) => {
    const version = h?.version ? `wsmoe ${h.version}` : 'wsmoe';
    $('server-status').title = [version, h?.commit].filter(Boolean).join(' · ');
  }).catch(() => setServerStatus('server unreachable', false));
  await loadStartData();
}

/** Presets, datasets and runs: at start-up, and again once a token is given. */
async function loadStartData() {
  try {
    state.presets = await api.presets();
    form.setPresets(state.presets);
  } catch (error) {
    if (error instanceof ApiError && error.status === 401) {
      setServerStatus('needs a token', false);
      return;
    }
    notify(`Presets: ${error.message}`);
  }
  await loadDatasets();
  loadColumns(form.value('dataset'));
  await refreshRuns();
  // Show the newest run straight away (a sweep's cells open from its group).
  if (!state.view && state.runs.length > 0) openRun(state.runs[0].id);
}

start();

// For scripts and the browser tests: the selected run's id and what it shows.
globalThis.wsmoe = {
  get selectedRun() { return state.view?.id ?? null; },
  get curvePoints() { return state.view?.store.size ?? 0; },
  get mode() { return state.view?.mode ?? null; },
  get selectedSweep() { return sweepPanel.id; },
  openRun,
  openSweep,
};
