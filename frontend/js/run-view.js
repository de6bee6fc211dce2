// The selected run's view: its header (status, progress, error), the trial and dimension menus, the
// downloads, the summary table, and its charts fed by the event stream (or, for an ended run, the
// stored points), redrawn in place at most every RENDER_MS. Each opened run gets a fresh state
// object; closing it stops its stream and ends its requests in flight.

import { api, ApiError, downloadRunFile } from './api.js';
import { followRun, TERMINAL } from './events.js';
import { progressFraction, progressDetail, formatTime } from './runs.js';
import { renderSummary, testedOn } from './summary.js';
import { renderLearned } from './learned-table.js';
import { learnedValues } from './lib/learned.js';
import { el, clear } from './dom.js';
import { CurveStore, parseCsv } from './lib/curves.js';
import { toOriginalUnits } from './lib/gaussian.js';
import { describeConfig } from './lib/config.js';
import { datasetName, trialSeed, PointsCache } from './lib/datasets.js';
import { summaryRow } from './lib/presets.js';
import { ContractError } from './lib/contract.js';
import { RunCharts } from './run-charts.js';

const $ = (id) => document.getElementById(id);
const RENDER_MS = 120;
const PREDICT_EVERY_MS = 1500;
const PREDICT_MAX_POINTS = 2000;

const plural = (n, word) => `${n} ${n === 1 ? word : `${word}s`}`;

/** GET /model and /predict answer 404 or 409 while a trial has no model: expected, not worth a word. */
const noModelYet = (error) => error instanceof ApiError && (error.status === 404 || error.status === 409);

export class RunView {
  /**
   * @param {{notify(text, kind), presets(): object[], fields(): object | null, onSelected(id | null), onRunChanged(run), onEnded(run)}} hooks
   *   fields: the form's field list (lib/config.js fieldsFromSchema), null until the schema has loaded;
   *   onRunChanged: the run's status or progress moved (for its row in the list); onEnded: it ended.
   */
  constructor(hooks) {
    this.hooks = hooks;
    this.view = null;
    this.charts = null;
    this.points = new PointsCache((name, seed) => api.datasetPoints(name, seed));
    this.wireControls();
  }

  get id() { return this.view?.id ?? null; }

  /** The open run as last fetched or streamed (null while loading or when none is open). */
  get run() { return this.view?.run ?? null; }

  get mode() { return this.view?.mode ?? null; }

  get curvePoints() { return this.view?.store.size ?? 0; }

  /** Creates the charts once Chart.js has loaded, and draws the open run into them. */
  setChart(Chart) {
    this.charts = new RunCharts(Chart);
    if (this.view) this.render(this.view, new Set(['curves', 'model', 'retention', 'predicted']));
    else this.charts.clear();
  }

  /** A problem loading a part of the view: a broken contract is said on the page, anything else in the console. */
  report(what, error) {
    if (error instanceof ContractError) {
      this.hooks.notify(`${what}: ${error.message}`);
      console.error(`wsmoe: ${what}`, error);
    } else {
      console.warn(`wsmoe: ${what}`, error);
    }
  }

  close() {
    const v = this.view;
    if (v) {
      v.follower?.stop();
      v.closed = true;
      v.controller.abort(); // its requests in flight end quietly
      clearTimeout(v.timer);
      clearTimeout(v.predicted.timer);
    }
    this.view = null;
    this.hooks.onSelected(null);
    $('run-title').textContent = 'No run selected';
    $('run-sub').textContent = 'Start a run from the form, or pick one from the list.';
    for (const id of ['run-status', 'run-live', 'run-progress-wrap', 'run-controls', 'run-error']) $(id).hidden = true;
    renderSummary($('summary-table'), []);
    $('summary-table').closest('.table-wrap').hidden = true;
    renderLearned($('learned-table'), []);
    this.charts?.clear();
  }

  async open(id) {
    if (this.view?.id === id) return;
    this.close();
    const v = {
      id,
      run: null,
      store: new CurveStore(),
      models: new Map(), // trial → model.json document (as sent)
      trial: 0,
      dims: [0, 1],
      output: 0,
      data: null, // dataset points of the selected trial's seed
      retention: null,
      predicted: { trial: -1, at: 0, busy: false, actual: [], predicted: [], version: null },
      follower: null,
      mode: 'loading',
      closed: false,
      ended: false,
      dirty: new Set(),
      timer: null,
      controller: new AbortController(),
    };
    v.signal = v.controller.signal;
    this.view = v;
    this.hooks.onSelected(id);
    $('run-title').textContent = `Run #${id}`;
    $('run-sub').textContent = 'Loading…';
    try {
      v.run = await api.run(id, { signal: v.signal });
    } catch (error) {
      if (!v.closed) $('run-sub').textContent = `Could not load run #${id}: ${error.message}`;
      return;
    }
    if (v.closed) return;
    this.renderHeader(v);
    this.setUpTrialSelect(v);
    this.renderSummary(v);
    this.loadTrialData(v);
    if (TERMINAL.has(v.run.status)) {
      // An ended run: its stored points, page by page.
      try {
        await this.catchUpCurves(v);
      } catch (error) {
        this.report('curves', error);
      }
      if (v.closed) return;
      this.markDirty(v, 'curves');
      v.mode = 'ended';
      await this.onEnded(v);
    } else {
      // The event stream replays the stored points (after Last-Event-ID, none yet) and goes on live.
      this.follow(v);
    }
  }

  /** The runs list polled (GET /api/runs): keeps the header in step while the run is not streaming (e.g. queued). */
  update(runs) {
    const v = this.view;
    const fresh = v?.run && runs.find((r) => r.id === v.id);
    if (!fresh || v.mode === 'stream') return;
    const statusChanged = fresh.status !== v.run.status;
    v.run = { ...v.run, ...fresh };
    this.renderHeader(v);
    // The stream reports the end itself; this catches it when the view is between streams.
    if (statusChanged && TERMINAL.has(fresh.status) && v.mode !== 'loading') this.onEnded(v);
  }

  async catchUpCurves(v) {
    for (let guard = 0; guard < 1000; guard++) {
      const { points, more } = await api.curves(v.id, Math.max(0, v.store.lastSeq), { signal: v.signal });
      if (v.closed) return;
      const added = v.store.add(points);
      if (!more || added === 0) return;
    }
  }

  follow(v) {
    const changed = () => {
      this.renderHeader(v);
      this.hooks.onRunChanged(v.run);
    };
    v.follower = followRun(v.id, {
      curve: (point) => {
        if (v.store.add([point]) > 0) this.markDirty(v, 'curves');
      },
      progress: (progress) => {
        v.run.progress = progress;
        // Progress means it runs, even if its `status` event is still to come.
        if (v.run.status === 'queued' && (progress.fraction > 0 || progress.trials.length > 0)) v.run.status = 'running';
        changed();
      },
      status: (s) => {
        const statusChanged = s.status !== v.run.status;
        v.run.status = s.status;
        if (s.error) v.run.error = s.error;
        if (statusChanged) changed();
      },
      model: (event) => {
        v.models.set(event.trial, event.model);
        if (event.trial === v.trial) this.markDirty(v, 'model');
      },
      poll: () => {
        // Polling mode: the live model comes from GET /model.
        if (this.canFetchModel(v)) this.fetchModel(v, v.trial);
      },
      mode: (mode) => {
        v.mode = mode;
        this.renderHeader(v);
        if (mode === 'ended') this.onEnded(v);
      },
      error: (error) => this.report('event stream', error),
    }, { after: Math.max(0, v.store.lastSeq) });
  }

  async onEnded(v) {
    if (v.closed || v.ended) return;
    v.ended = true;
    try {
      v.run = await api.run(v.id, { signal: v.signal });
    } catch (error) {
      if (!v.closed) this.report('run', error);
    }
    if (v.closed) return;
    await this.catchUpCurves(v).catch((error) => this.report('curves', error));
    this.renderHeader(v);
    this.renderSummary(v);
    this.markDirty(v, 'curves');
    // Only a finished run keeps its models (a failed or cancelled one shows the last live model it sent).
    if (v.run.status === 'finished') {
      await this.fetchModel(v, v.trial);
      this.loadRetention(v);
    }
    this.hooks.onEnded(v.run);
  }

  /** GET /model answers for a finished run, and for a running one once the trial has curve points. */
  canFetchModel(v) {
    if (v.run?.status === 'finished') return true;
    return v.run?.status === 'running' && v.store.points(v.trial).length > 0;
  }

  async fetchModel(v, trial) {
    if (v.fetchingModel) return;
    v.fetchingModel = true;
    try {
      const model = await api.model(v.id, trial, { signal: v.signal });
      if (v.closed) return;
      v.models.set(trial, model);
      if (trial === v.trial) this.markDirty(v, 'model');
    } catch (error) {
      if (!v.closed && !noModelYet(error)) this.report('model', error);
    } finally {
      v.fetchingModel = false;
    }
  }

  async loadRetention(v) {
    try {
      const text = await api.file(v.id, 'retention.csv', { signal: v.signal });
      if (v.closed) return;
      v.retention = parseCsv(text).rows;
    } catch (error) {
      if (v.closed) return;
      v.retention = [];
      this.report('retention', error);
    }
    this.markDirty(v, 'retention');
  }

  /** The dataset points the selected trial learnt from (its dataset at its seed). */
  async loadTrialData(v) {
    const trial = v.trial;
    try {
      const data = await this.points.get(datasetName(v.run.config), trialSeed(v.run, trial));
      if (v.closed || v.trial !== trial) return;
      v.data = data;
      this.setUpViewControls(v);
      this.markDirty(v, 'model');
    } catch (error) {
      if (!v.closed) this.report('dataset points', error);
    }
  }

  setUpTrialSelect(v) {
    const select = $('trial-select');
    clear(select);
    for (let t = 0; t < v.run.config.trials; t++) select.append(el('option', { value: String(t) }, `${t} (seed ${trialSeed(v.run, t)})`));
    select.value = String(v.trial);
    $('run-controls').hidden = false;
  }

  setUpViewControls(v) {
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
    $('model-caption').textContent = D === 1 ? 'Experts and prediction' : 'Inputs and gates (1σ solid, 2σ dashed)';
    $('model-note').hidden = D !== 1;
    $('model-note-nd').hidden = D === 1;
  }

  renderHeader(v) {
    const run = v.run;
    if (!run) return;
    $('run-title').textContent = `Run #${run.id}`;
    const times = [run.created ? `created ${formatTime(run.created)}` : '', run.started ? `started ${formatTime(run.started)}` : '',
      run.finished ? `ended ${formatTime(run.finished)}` : ''].filter(Boolean).join(' · ');
    $('run-sub').textContent = [describeConfig(run.config), plural(run.config.trials, 'trial'), times].filter(Boolean).join(' · ');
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

  renderSummary(v) {
    const run = v.run;
    const row = run.summary ? summaryRow(run, this.hooks.presets()) : null;
    renderSummary($('summary-table'), row ? [row] : [], {
      caption: row ? `Summary over ${plural(run.summary.trials, 'trial')} on ${testedOn(run.summary)}${row.published ? '; beneath, the thesis’ figures as printed (in Tables 6.1–6.4 its “RMSE” behaves like an MSE)' : ''}` : '',
    });
    $('summary-table').closest('.table-wrap').hidden = !row;
    renderLearned($('learned-table'), learnedValues(this.hooks.fields(), run));
  }

  // ---------------------------------------------------------------- rendering (throttled)

  markDirty(v, part) {
    v.dirty.add(part);
    if (v.timer) return;
    v.timer = setTimeout(() => {
      v.timer = null;
      if (v.closed) return;
      const dirty = new Set(v.dirty);
      v.dirty.clear();
      this.render(v, dirty);
    }, RENDER_MS);
  }

  render(v, dirty) {
    const charts = this.charts;
    if (!charts) return;
    if (dirty.has('curves')) {
      charts.curves(v.store, v.trial, { rmseLog: $('rmse-log').checked });
      // A trial with points but no model yet (polling, or a finished run): fetch it.
      if (!v.models.has(v.trial) && this.canFetchModel(v)) this.fetchModel(v, v.trial);
    }
    if (dirty.has('model')) {
      const raw = v.models.get(v.trial) ?? null;
      charts.model(raw ? toOriginalUnits(raw) : null, v.data, { dims: v.dims, output: v.output, gatesLog: $('gates-log').checked });
      if (raw) this.requestPrediction(v);
    }
    if (dirty.has('predicted') || dirty.has('model')) {
      const p = v.predicted;
      const name = v.data?.outputNames[v.output] ?? 'y';
      if (p.trial === v.trial) charts.predicted(p.actual, p.predicted, name);
      else charts.predicted([], [], name);
    }
    if (dirty.has('retention')) charts.retention(v.retention, v.trial, v.run?.status);
  }

  /** Predicted against actual via POST /predict on (at most PREDICT_MAX_POINTS of) the test points, at most every PREDICT_EVERY_MS. */
  requestPrediction(v) {
    const p = v.predicted;
    if (v.closed || !v.data || p.busy) return;
    const now = Date.now();
    const finalModel = TERMINAL.has(v.run?.status);
    const version = v.models.get(v.trial);
    if (p.trial === v.trial && p.version === version) return;
    if (!finalModel && p.trial === v.trial && now - p.at < PREDICT_EVERY_MS) {
      clearTimeout(p.timer);
      p.timer = setTimeout(() => this.requestPrediction(v), PREDICT_EVERY_MS - (now - p.at));
      return;
    }
    const trial = v.trial;
    const test = v.data.test;
    const step = Math.max(1, Math.ceil(test.inputs.length / PREDICT_MAX_POINTS));
    const idx = [];
    for (let n = 0; n < test.inputs.length; n += step) idx.push(n);
    if (idx.length === 0) return;
    p.busy = true;
    p.at = now;
    api.predict(v.id, trial, idx.map((n) => test.inputs[n]), { signal: v.signal }).then((y) => {
      if (v.closed || v.trial !== trial) return;
      p.trial = trial;
      p.version = version;
      p.actual = idx.map((n) => test.targets[n][v.output]);
      p.predicted = y.map((row) => row[v.output]);
      this.markDirty(v, 'predicted');
    }).catch((error) => {
      if (!v.closed && !noModelYet(error)) this.report('predict', error);
    }).finally(() => {
      p.busy = false;
    });
  }

  // ---------------------------------------------------------------- view controls

  wireControls() {
    const withView = (action) => () => {
      if (this.view) action(this.view);
    };
    $('trial-select').addEventListener('change', withView((v) => {
      v.trial = Number($('trial-select').value);
      v.data = null;
      v.predicted.trial = -1;
      this.loadTrialData(v);
      if (!v.models.has(v.trial) && this.canFetchModel(v)) this.fetchModel(v, v.trial);
      for (const part of ['curves', 'model', 'retention']) this.markDirty(v, part);
    }));
    for (const id of ['dim-x', 'dim-y']) {
      $(id).addEventListener('change', withView((v) => {
        v.dims = [Number($('dim-x').value), Number($('dim-y').value)];
        this.markDirty(v, 'model');
      }));
    }
    $('output-select').addEventListener('change', withView((v) => {
      v.output = Number($('output-select').value);
      v.predicted.trial = -1;
      this.markDirty(v, 'model');
    }));
    $('rmse-log').addEventListener('change', withView((v) => this.markDirty(v, 'curves')));
    $('gates-log').addEventListener('change', withView((v) => this.markDirty(v, 'model')));
    document.querySelector('.downloads').addEventListener('click', async (event) => {
      const button = event.target.closest('button[data-file]');
      const v = this.view;
      if (!button || !v) return;
      button.disabled = true;
      try {
        await downloadRunFile(v.id, button.dataset.file);
      } catch (error) {
        this.hooks.notify(`Download ${button.dataset.file}: ${error.message}`);
      } finally {
        button.disabled = false;
      }
    });
  }
}
