// The REST client of docs/api.md. Every request carries the token of this tab
// (sessionStorage) as `Authorization: Bearer`; a 401 asks for the token once
// (a small dialog), keeps it for the tab and repeats the request. Tokens never
// go into a URL.

import { expectObject, expectArray, expectString, expectBoolean, expectInteger, arrayAt } from './lib/contract.js';
import { datasetPoints } from './lib/datasets.js';

const TOKEN_KEY = 'wsmoe.token';

export class ApiError extends Error {
  constructor(status, message, field = null, body = null) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.field = field;
    this.body = body;
  }
}

let tokenPrompt = null; // the pending dialog, shared by every request that got a 401
let tokenAsker = defaultAsker;
let memoryToken = ''; // when sessionStorage is unavailable

export function getToken() {
  try {
    return sessionStorage.getItem(TOKEN_KEY) || '';
  } catch {
    return '';
  }
}

export function setToken(token) {
  try {
    if (token) sessionStorage.setItem(TOKEN_KEY, token);
    else sessionStorage.removeItem(TOKEN_KEY);
  } catch {
    /* storage disabled: the token lives as long as the page */
  }
  memoryToken = token;
}

function currentToken() {
  return getToken() || memoryToken;
}

/** Replaces how the token is asked for: asker(rejected: boolean) → Promise<string | null>. */
export function setTokenAsker(asker) {
  tokenAsker = asker;
}

async function defaultAsker() {
  return null;
}

/** Asks for a token (one dialog however many requests are waiting); null when the user gives up. */
function askToken(rejected) {
  if (!tokenPrompt) {
    tokenPrompt = Promise.resolve(tokenAsker(rejected)).finally(() => {
      tokenPrompt = null;
    });
  }
  return tokenPrompt;
}

/** The headers of every request: the token and whatever the caller adds. */
export function authHeaders(extra = {}) {
  const headers = { ...extra };
  const token = currentToken();
  if (token) headers.Authorization = `Bearer ${token}`;
  return headers;
}

/**
 * fetch() with the token; on 401 asks for one and tries again.
 * Returns the Response (any status but 401); throws ApiError(401) when no token is given.
 */
export async function authFetch(path, options = {}) {
  let rejected = false;
  for (;;) {
    const sentToken = currentToken();
    const response = await fetch(path, { ...options, headers: authHeaders(options.headers) });
    if (response.status !== 401) return response;
    // Another request may have got a new token meanwhile: retry with it before asking.
    if (currentToken() && currentToken() !== sentToken) continue;
    if (sentToken) rejected = true;
    const token = await askToken(rejected);
    if (!token) throw new ApiError(401, 'This server needs an access token.');
    setToken(token);
  }
}

async function errorFrom(response) {
  let body = null;
  let message = `${response.status} ${response.statusText}`;
  let field = null;
  try {
    body = await response.json();
    if (body && typeof body.error === 'string') message = body.error;
    if (body && typeof body.field === 'string' && body.field !== '') field = body.field;
  } catch {
    /* not JSON */
  }
  return new ApiError(response.status, message, field, body);
}

/** A JSON request: returns the parsed body (null for 204), throws ApiError for any error status. */
export async function request(path, { method = 'GET', body, headers = {}, signal } = {}) {
  const options = { method, headers: { Accept: 'application/json', ...headers }, signal };
  if (body !== undefined) {
    if (typeof body === 'string' || body instanceof Blob) {
      options.body = body;
    } else {
      options.body = JSON.stringify(body);
      options.headers['Content-Type'] = 'application/json';
    }
  }
  const response = await authFetch(path, options);
  if (!response.ok) throw await errorFrom(response);
  if (response.status === 204) return null;
  const text = await response.text();
  return text === '' ? null : JSON.parse(text);
}

/** A file of a run as text (CSV / JSON), with the token. */
export async function fetchText(path, { signal } = {}) {
  const response = await authFetch(path, { signal });
  if (!response.ok) throw await errorFrom(response);
  return response.text();
}

const enc = encodeURIComponent;

/** A run as GET /api/runs/{id} and the list of GET /api/runs send it: {id, status, config, …}. */
function runBody(body, where) {
  expectObject(body, where);
  expectInteger(body.id, `${where} id`);
  expectString(body.status, `${where} status`);
  expectObject(body.config, `${where} config`);
  return body;
}

/** The 202 of POST /api/runs, /retry and /api/sweeps: {id, status, …}. */
function createdBody(body, where) {
  expectInteger(expectObject(body, where).id, `${where} id`);
  return body;
}

/**
 * The routes of docs/api.md. Each checks that the body has the shape the server sends (throwing a
 * ContractError that names the route otherwise) and returns it.
 */
export const api = {
  health: async () => expectObject(await request('/api/health'), 'GET /api/health'),
  /** The config schema the form is built from (lib/config.js fieldsFromSchema checks the rest). */
  configSchema: async () => expectObject(await request('/api/config/schema'), 'GET /api/config/schema'),
  /** The summary's fields: [{name, type, better, label, title, column, heading, group, digits, …}]. */
  summaryFields: async () => expectArray(await request('/api/summary/fields'), 'GET /api/summary/fields'),
  presets: async () => expectArray(await request('/api/presets'), 'GET /api/presets'),
  datasets: async () => expectArray(await request('/api/datasets'), 'GET /api/datasets'),
  /** A dataset's points for `seed`, in the charts' shape (lib/datasets.js datasetPoints). */
  datasetPoints: async (name, seed) => datasetPoints(await request(`/api/datasets/${enc(name)}?seed=${enc(seed)}`)),
  uploadDataset: async (name, outputs, csv) => {
    const body = await request(`/api/datasets?name=${enc(name)}&outputs=${enc(outputs)}`, {
      method: 'POST', body: csv, headers: { 'Content-Type': 'text/csv' },
    });
    expectString(expectObject(body, 'POST /api/datasets').name, 'POST /api/datasets name');
    return body;
  },
  deleteDataset: (name) => request(`/api/datasets/${enc(name)}`, { method: 'DELETE' }),
  /** Runs, newest first; `sweep`: 'none' for the runs outside any sweep, an id for a sweep's cells. */
  runs: async ({ limit = 100, offset = 0, status, sweep } = {}) => {
    const query = new URLSearchParams({ limit: String(limit), offset: String(offset) });
    if (status) query.set('status', status);
    if (sweep !== undefined) query.set('sweep', String(sweep));
    const runs = arrayAt(await request(`/api/runs?${query}`), 'runs', 'GET /api/runs');
    runs.forEach((run, i) => runBody(run, `GET /api/runs runs[${i}]`));
    return runs;
  },
  run: async (id, opts) => runBody(await request(`/api/runs/${enc(id)}`, opts), `GET /api/runs/${id}`),
  createRun: async (config) => createdBody(await request('/api/runs', { method: 'POST', body: config }), 'POST /api/runs'),
  cancelRun: (id) => request(`/api/runs/${enc(id)}/cancel`, { method: 'POST' }),
  retryRun: async (id) => createdBody(await request(`/api/runs/${enc(id)}/retry`, { method: 'POST' }), `POST /api/runs/${id}/retry`),
  deleteRun: (id) => request(`/api/runs/${enc(id)}`, { method: 'DELETE' }),
  /** One page of curve points after seq `after`: {points, more} (more: another page is waiting). */
  curves: async (id, after = 0, opts) => {
    const where = `GET /api/runs/${id}/curves`;
    const body = await request(`/api/runs/${enc(id)}/curves?after=${enc(after)}`, opts);
    return { points: arrayAt(body, 'points', where), more: expectBoolean(body.more, `${where} more`) };
  },
  /** A trial's model.json document ({gates, experts, …}). */
  model: async (id, trial, opts) => {
    const body = await request(`/api/runs/${enc(id)}/model?trial=${enc(trial)}`, opts);
    arrayAt(body, 'gates', `GET /api/runs/${id}/model`);
    return body;
  },
  /** The predictions for the input rows `x`: [[y…], …]. */
  predict: async (id, trial, x, opts) =>
    arrayAt(await request(`/api/runs/${enc(id)}/predict`, { method: 'POST', body: { trial, x }, ...opts }), 'y', `POST /api/runs/${id}/predict`),
  file: (id, name, opts) => fetchText(`/api/runs/${enc(id)}/${enc(name)}`, opts),
  sweeps: async ({ limit = 100, offset = 0 } = {}) =>
    arrayAt(await request(`/api/sweeps?limit=${enc(limit)}&offset=${enc(offset)}`), 'sweeps', 'GET /api/sweeps'),
  /** A sweep with its `cells`. */
  sweep: async (id, opts) => {
    const body = await request(`/api/sweeps/${enc(id)}`, opts);
    arrayAt(body, 'cells', `GET /api/sweeps/${id}`);
    return body;
  },
  /** {config, grid: {key: [values]} | random: {samples, ranges: {key: range}}, rank}: 202 {id, cells}. */
  createSweep: async (spec) => {
    const body = createdBody(await request('/api/sweeps', { method: 'POST', body: spec }), 'POST /api/sweeps');
    expectInteger(body.cells, 'POST /api/sweeps cells');
    return body;
  },
  cancelSweep: (id) => request(`/api/sweeps/${enc(id)}/cancel`, { method: 'POST' }),
  deleteSweep: (id) => request(`/api/sweeps/${enc(id)}`, { method: 'DELETE' }),
};

let summaryFieldsRequest = null;

/** GET /api/summary/fields, asked once per page (again after a failure). */
export function summaryFields() {
  summaryFieldsRequest ??= api.summaryFields().catch((error) => {
    summaryFieldsRequest = null;
    throw error;
  });
  return summaryFieldsRequest;
}

/** Downloads a run's file through fetch (with the token) → Blob → object URL; never a token in a URL. */
export function downloadRunFile(id, name) {
  return downloadFile(`/api/runs/${enc(id)}/${enc(name)}`, `wsmoe-run-${id}-${name}`);
}

/** Downloads a sweep's sweep.csv, as downloadRunFile does a run's files. */
export function downloadSweepCsv(id) {
  return downloadFile(`/api/sweeps/${enc(id)}/sweep.csv`, `wsmoe-sweep-${id}.csv`);
}

async function downloadFile(path, filename) {
  const response = await authFetch(path);
  if (!response.ok) throw await errorFrom(response);
  const blob = await response.blob();
  const url = URL.createObjectURL(blob);
  const link = document.createElement('a');
  link.href = url;
  link.download = filename;
  link.rel = 'noopener';
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
