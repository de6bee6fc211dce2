// Datasets as the run view uses them (docs/api.md, "Datasets"): which dataset and seed a run's trial
// learnt from, the points GET /api/datasets/{name}?seed=S sends in the charts' shape, a cache of
// them, and the input columns of a listed dataset for the split column menu. Pure (unit tested).

import { ContractError, expectObject, expectArray, expectString, expectNumber, mismatch } from './contract.js';

/** The dataset name of a run's resolved config: `dataset` is a name or {name, …} (docs/config.md). */
export function datasetName(config) {
  const dataset = expectObject(config, 'a run\u2019s config').dataset;
  if (typeof dataset === 'string') return dataset;
  if (dataset !== null && typeof dataset === 'object' && typeof dataset.name === 'string') return dataset.name;
  return mismatch('a run\u2019s config.dataset', 'a name or {"name": …}', dataset);
}

/**
 * The seed of trial `trial` of a run: the one the server reports for a finished run (its `trials`
 * rows), else the engine's rule that trial t of a config with seed s uses seed s + t
 * (experiment/runner.cpp; the server does not send a running run's seeds). The one place the
 * dashboard knows that rule.
 */
export function trialSeed(run, trial) {
  const reported = Array.isArray(run.trials) ? run.trials.find((t) => t.trial === trial) : undefined;
  if (reported !== undefined) return expectNumber(reported.seed, `GET /api/runs/${run.id} trials[${trial}].seed`);
  return expectNumber(run.config.seed, `GET /api/runs/${run.id} config.seed`) + trial;
}

/** Checks rows of a points matrix: an array of arrays of `width` finite numbers. */
function rows(value, width, where) {
  expectArray(value, where);
  value.forEach((row, n) => {
    if (!Array.isArray(row) || row.length !== width || !row.every(Number.isFinite)) {
      mismatch(`${where}[${n}]`, `${width} finite numbers`, row);
    }
  });
  return value;
}

/**
 * The points of GET /api/datasets/{name}?seed=S as the charts use them:
 * {train: {inputs, targets}, test: {inputs, targets}, inputNames, outputNames}.
 * Throws a ContractError when the body is not what the server sends.
 */
export function datasetPoints(body) {
  const where = `GET /api/datasets/${expectObject(body, 'GET /api/datasets/{name}').name ?? '{name}'}`;
  const inputNames = expectArray(body.input_names, `${where} input_names`);
  const outputNames = expectArray(body.output_names, `${where} output_names`);
  inputNames.forEach((n, i) => expectString(n, `${where} input_names[${i}]`));
  outputNames.forEach((n, i) => expectString(n, `${where} output_names[${i}]`));
  const part = (name) => {
    const p = expectObject(body[name], `${where} ${name}`);
    return {
      inputs: rows(p.inputs, inputNames.length, `${where} ${name}.inputs`),
      targets: rows(p.targets, outputNames.length, `${where} ${name}.targets`),
    };
  };
  return { train: part('train'), test: part('test'), inputNames, outputNames };
}

/** The points of each (dataset, seed) asked for, loaded once: `load(name, seed)` → Promise of datasetPoints. */
export class PointsCache {
  constructor(load) {
    this.load = load;
    this.entries = new Map();
  }

  get(name, seed) {
    const key = JSON.stringify([name, seed]);
    if (!this.entries.has(key)) {
      const promise = Promise.resolve().then(() => this.load(name, seed));
      promise.catch(() => this.entries.delete(key)); // a failure is tried again next time
      this.entries.set(key, promise);
    }
    return this.entries.get(key);
  }
}

/**
 * The input names of dataset `name` in the list of GET /api/datasets (its columns but the last
 * `outputs`), or null when the list does not describe its columns (unknown, or a built-in whose
 * files are missing on the server).
 */
export function inputColumns(datasets, name) {
  const dataset = datasets.find((d) => d.name === name);
  if (!dataset || dataset.columns === undefined) return null;
  const columns = expectArray(dataset.columns, `GET /api/datasets ${name}.columns`);
  if (!Number.isInteger(dataset.outputs) || dataset.outputs < 1 || dataset.outputs >= columns.length) {
    throw new ContractError(`GET /api/datasets ${name}: outputs ${dataset.outputs} does not fit its ${columns.length} columns`);
  }
  return columns.slice(0, columns.length - dataset.outputs);
}
