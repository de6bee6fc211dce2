// The dashboard's wiring: the notice and the server status in the top bar, the token dialog, the
// form, the runs panel, the selected run's view, the sweep, compare and results views, and the start-up.

import { api, ApiError, setTokenAsker } from './api.js';
import { RunForm } from './form.js';
import { RunsPanel } from './runs-panel.js';
import { RunView } from './run-view.js';
import { CompareView } from './compare-view.js';
import { ResultsView } from './results-view.js';
import { SweepPanel } from './sweeps.js';
import { TokenDialog } from './token-dialog.js';
import { loadChart } from './charts/base.js';
import { inputColumns } from './lib/datasets.js';
import { fieldsFromSchema } from './lib/config.js';

const $ = (id) => document.getElementById(id);
const NOTICE_MS = 3500;

const plural = (n, word) => `${n} ${n === 1 ? word : `${word}s`}`;

let noticeTimer = null;
function notify(text, kind = 'error') {
  const notice = $('notice');
  $('notice-text').textContent = text;
  notice.className = `notice ${kind}`;
  notice.hidden = !text;
  clearTimeout(noticeTimer);
  if (text && kind !== 'error') noticeTimer = setTimeout(() => { notice.hidden = true; }, NOTICE_MS);
}
$('notice-close').addEventListener('click', () => { $('notice').hidden = true; });

function serverStatus(text, ok) {
  const status = $('server-status');
  status.textContent = text;
  status.classList.toggle('down', !ok);
}

let presets = [];
let datasets = [];
let form = null; // built once the config schema has loaded (loadStartData)

const runView = new RunView({
  notify,
  presets: () => presets,
  fields: () => form?.fields ?? null,
  onSelected: (id) => runsPanel.setSelected(id),
  onRunChanged: (run) => runsPanel.updateRun(run),
  onEnded: (run) => {
    runsPanel.updateRun(run);
    runsPanel.refresh();
  },
});

const compareView = new CompareView({ notify, presets: () => presets });

const resultsView = new ResultsView({
  notify,
  presets: () => presets,
  finishedRuns: () => runsPanel.runs.filter((r) => r.status === 'finished'),
  openRun: (id) => runView.open(id),
});

const sweepPanel = new SweepPanel({ onOpenRun: (id) => runView.open(id), onEnded: () => runsPanel.refresh(), notify });

function openSweep(id) {
  runsPanel.selectSweep(id);
  sweepPanel.open(id);
}

const runsPanel = new RunsPanel({
  notify,
  serverStatus,
  openRun: (id) => runView.open(id),
  openSweep,
  compare: (ids) => compareView.open(ids),
  results: (ids) => resultsView.open(ids),
  deleting: ({ run, sweep }) => {
    // Stop following it first: its stream ends with the deletion.
    if (run !== undefined && runView.id === run) runView.close();
    if (sweep !== undefined) {
      if (sweepPanel.id === sweep) sweepPanel.close();
      if (runView.run?.sweep?.id === sweep) runView.close();
    }
  },
  refreshed: (runs) => {
    form.setFinishedRuns(runs.filter((r) => r.status === 'finished'));
    runView.update(runs);
  },
});

/** The run form from the field list of the served config schema. */
function buildForm(fields) {
  sweepPanel.setFields(fields);
  return new RunForm($('run-form'), fields, {
    onSubmitted: async (id) => {
      notify(`Run #${id} started.`, 'info');
      await runsPanel.refresh();
      runView.open(id);
    },
    onSweepSubmitted: async (id, cells) => {
      notify(`Sweep #${id} started: ${plural(cells, 'cell')}.`, 'info');
      await runsPanel.refresh();
      openSweep(id);
    },
    onDatasetChange: (name) => showColumns(name),
    onUploaded: () => loadDatasets(),
  });
}

async function loadDatasets() {
  try {
    datasets = await api.datasets();
    form.setDatasets(datasets);
  } catch (error) {
    notify(`Datasets: ${error.message}`);
  }
}

/** The split column menu: the chosen dataset's inputs as GET /api/datasets lists them. */
function showColumns(name) {
  try {
    form.setColumns(inputColumns(datasets, name));
  } catch (error) {
    notify(`Datasets: ${error.message}`);
  }
}

// ------------------------------------------------------------------ start-up

const tokenDialog = new TokenDialog(() => loadStartData());

/** Whether `error` is the server asking for a token (said in the top bar; its button starts again). */
function needsToken(error) {
  if (!(error instanceof ApiError && error.status === 401)) return false;
  serverStatus('needs a token', false);
  return true;
}

/** The config schema (and the form built from it), presets, datasets and runs: at start-up, and again once a token is given. */
async function loadStartData() {
  if (!form) {
    try {
      form = buildForm(fieldsFromSchema(await api.configSchema()));
    } catch (error) {
      if (!needsToken(error)) notify(`The run form needs the config schema: ${error.message}`);
      return;
    }
  }
  try {
    presets = await api.presets();
    form.setPresets(presets);
  } catch (error) {
    if (needsToken(error)) return;
    notify(`Presets: ${error.message}`);
  }
  await loadDatasets();
  showColumns(form.value('dataset'));
  await runsPanel.refresh();
  // Show the newest run straight away (a sweep's cells open from its group).
  if (runView.id === null && runsPanel.runs.length > 0) runView.open(runsPanel.runs[0].id);
}

function start() {
  setTokenAsker((rejected) => tokenDialog.ask(rejected));
  runView.close();
  loadChart().then((Chart) => {
    runView.setChart(Chart);
    compareView.setChart(Chart);
    resultsView.setChart(Chart);
  }).catch((error) => {
    notify('Charts are unavailable: frontend/vendor/chart.umd.js is missing. Run `npm ci && npm run vendor` in frontend/ and rebuild.');
    console.warn('wsmoe: Chart.js did not load', error);
  });
  api.health().then((h) => {
    $('server-status').title = [`wsmoe ${h.version}`, h.commit].filter(Boolean).join(' · ');
  }).catch(() => serverStatus('server unreachable', false));
  loadStartData();
}

start();

// For scripts and the browser tests: the selected run's id and what it shows.
globalThis.wsmoe = {
  get selectedRun() { return runView.id; },
  get curvePoints() { return runView.curvePoints; },
  get mode() { return runView.mode; },
  get selectedSweep() { return sweepPanel.id; },
  openRun: (id) => runView.open(id),
  openSweep,
};
