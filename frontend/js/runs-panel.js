// The runs panel: the list of runs and sweeps (runs.js RunList) polled every POLL_MS, its cancel,
// retry and delete buttons (deleting asks for a second click), the cells of unfolded sweeps, the
// compare and results toolbar, and the server status in the top bar.

import { api, ApiError } from './api.js';
import { RunList, laterRunState } from './runs.js';
import { ContractError } from './lib/contract.js';

const $ = (id) => document.getElementById(id);
const POLL_MS = 2000;
const CONFIRM_MS = 4000;

export class RunsPanel {
  /**
   * @param {{notify(text, kind), serverStatus(text, ok), openRun(id), openSweep(id), compare(ids), results(ids),
   *          deleting(what: {run} | {sweep}), refreshed(runs)}} hooks
   *   deleting: a run or sweep is about to be deleted (stop showing it); refreshed: the runs outside any sweep, polled.
   */
  constructor(hooks) {
    this.hooks = hooks;
    this.runs = []; // the runs outside any sweep
    this.sweeps = [];
    this.timer = null;
    this.refreshes = 0; // refresh() calls made: the answer of the latest is the one shown
    this.list = new RunList($('run-list'), {
      onSelect: (id) => hooks.openRun(id),
      onCompareChange: (ids) => {
        $('compare-button').disabled = ids.length < 2;
        $('compare-hint').textContent = ids.length < 2 ? 'Tick two or more runs to compare them' : `${ids.length} runs ticked`;
      },
      onCancel: (id) => this.cancel(() => api.cancelRun(id), `Run #${id}`),
      onRetry: (id) => this.retry(id),
      onDelete: (id) => this.confirmTwice(this.list.rows.get(id)?.remove, () => {
        hooks.deleting({ run: id });
        return api.deleteRun(id).then(() => hooks.notify(`Run #${id} deleted.`, 'info'));
      }, `Delete run #${id}`),
      onSelectSweep: (id) => hooks.openSweep(id),
      onToggleSweep: (id, open) => { if (open) this.loadSweepCells(id); },
      onCancelSweep: (id) => this.cancel(() => api.cancelSweep(id), `Sweep #${id}`),
      onDeleteSweep: (id) => this.confirmTwice(this.list.rows.get(`sweep-${id}`)?.remove, () => {
        hooks.deleting({ sweep: id });
        return api.deleteSweep(id).then(() => hooks.notify(`Sweep #${id} deleted.`, 'info'));
      }, `Delete sweep #${id}`),
    });
    $('compare-button').addEventListener('click', () => hooks.compare(this.list.comparedIds()));
    $('results-button').addEventListener('click', () => hooks.results(this.list.comparedIds()));
    $('refresh-runs').addEventListener('click', () => this.refresh());
  }

  setSelected(id) {
    this.list.setSelected(id);
  }

  selectSweep(id) {
    this.list.setSelectedSweep(id);
  }

  /** A run's status or progress as its view knows it (between polls). */
  updateRun(run) {
    const i = this.runs.findIndex((r) => r.id === run.id);
    if (i < 0) return;
    this.runs[i] = laterRunState(this.runs[i], { ...this.runs[i], status: run.status, progress: run.progress, error: run.error });
    this.list.update(this.runs, this.sweeps);
  }

  /** Fetches the runs and sweeps and polls again in POLL_MS (not without a token: the top bar's button starts it again). */
  async refresh() {
    clearTimeout(this.timer);
    // Refreshes overlap (the timer, a cancel, a retry, a run's end) and their answers can come in any order.
    // Only the latest one is shown: an earlier poll's list would drop a run created since, and with it the
    // row's state (a delete waiting for its second click).
    const request = ++this.refreshes;
    try {
      const [polled, sweeps] = await Promise.all([api.runs({ limit: 100, sweep: 'none' }), api.sweeps({ limit: 50 })]);
      if (request !== this.refreshes) return; // a later refresh shows its answer and polls on
      // A poll can be answered after a live update of a run it predates: keep the later state of each.
      const known = new Map(this.runs.map((run) => [run.id, run]));
      const runs = polled.map((run) => laterRunState(known.get(run.id), run));
      this.runs = runs;
      this.sweeps = sweeps;
      this.list.update(runs, sweeps);
      for (const id of this.list.openSweeps()) this.loadSweepCells(id);
      const count = (status) => runs.filter((r) => r.status === status).length
        + sweeps.reduce((n, s) => n + s.progress[status], 0);
      this.hooks.serverStatus(`${count('running')} running · ${count('queued')} queued`, true);
      this.hooks.refreshed(runs);
    } catch (error) {
      if (request !== this.refreshes) return;
      if (error instanceof ApiError && error.status === 401) {
        this.hooks.serverStatus('needs a token', false);
        return;
      }
      if (error instanceof ContractError) this.hooks.notify(`Runs: ${error.message}`);
      this.hooks.serverStatus(error instanceof ContractError ? 'unexpected answer' : 'server unreachable', false);
    }
    this.timer = setTimeout(() => this.refresh(), POLL_MS);
  }

  /** The cells of an unfolded sweep in the list. */
  async loadSweepCells(id) {
    try {
      this.list.setSweepCells(id, await api.sweep(id));
    } catch (error) {
      this.hooks.notify(`Sweep #${id}: ${error.message}`);
    }
  }

  async retry(id) {
    try {
      const { id: retried } = await api.retryRun(id);
      await this.refresh();
      this.hooks.openRun(retried);
    } catch (error) {
      this.hooks.notify(`Retry run #${id}: ${error.message}`);
    }
  }

  /** Cancels a run or a sweep through `request`, saying so. */
  async cancel(request, what) {
    try {
      await request();
      this.hooks.notify(`${what} cancelled.`, 'info');
    } catch (error) {
      this.hooks.notify(`Cancel ${what.toLowerCase()}: ${error.message}`);
    }
    this.refresh();
  }

  /** Deleting asks for a second click on the same button (no blocking confirm()), then runs `action`. */
  confirmTwice(button, action, what) {
    if (!button) return;
    if (button.dataset.confirm !== '1') {
      button.dataset.confirm = '1';
      button.textContent = 'Really delete?';
      setTimeout(() => {
        button.dataset.confirm = '';
        button.textContent = 'Delete';
      }, CONFIRM_MS);
      return;
    }
    button.disabled = true;
    action().catch((error) => this.hooks.notify(`${what}: ${error.message}`))
      .finally(() => { button.disabled = false; this.refresh(); });
  }
}
