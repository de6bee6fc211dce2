// The REST client of DESIGN.md §8. Every request carries the token of this tab
// (sessionStorage) as `Authorization: Bearer`; a 401 asks for the token once
// (a small dialog), keeps it for the tab and repeats the request. Tokens never
// go into a URL.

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

/** A list out of the shapes a list endpoint may answer with: [..] or {runs|datasets|presets|points|items: [..]}. */
export function listOf(body, ...keys) {
  if (Array.isArray(body)) return body;
  if (body && typeof body === 'object') {
    for (const key of [...keys, 'items', 'data']) if (Array.isArray(body[key])) return body[key];
  }
  return [];
}

const enc = encodeURIComponent;

export const api = {
  health: () => request('/api/health'),
  /** The summary's fields: [{name, type, better, label, title, column, heading, group, digits, …}]. */
  summaryFields: () => request('/api/summary/fields'),
  presets: async () => listOf(await request('/api/presets'), 'presets'),
  datasets: async () => listOf(await request('/api/datasets'), 'datasets'),
  dataset: (name, seed) => request(`/api/datasets/${enc(name)}${seed !== undefined ? `?seed=${enc(seed)}` : ''}`),
  uploadDataset: (name, outputs, csv) =>
    request(`/api/datasets?name=${enc(name)}&outputs=${enc(outputs)}`, {
      method: 'POST', body: csv, headers: { 'Content-Type': 'text/csv' },
    }),
  deleteDataset: (name) => request(`/api/datasets/${enc(name)}`, { method: 'DELETE' }),
  /** Runs, newest first; `sweep`: 'none' for the runs outside any sweep, an id for a sweep's cells. */
  runs: async ({ limit = 100, offset = 0, status, sweep } = {}) => {
    const query = new URLSearchParams({ limit: String(limit), offset: String(offset) });
    if (status) query.set('status', status);
    if (sweep !== undefined) query.set('sweep', String(sweep));
    return listOf(await request(`/api/runs?${query}`), 'runs');
  },
  run: (id, opts) => request(`/api/runs/${enc(id)}`, opts),
  createRun: (config) => request('/api/runs', { method: 'POST', body: config }),
  cancelRun: (id) => request(`/api/runs/${enc(id)}/cancel`, { method: 'POST' }),
  retryRun: (id) => request(`/api/runs/${enc(id)}/retry`, { method: 'POST' }),
  deleteRun: (id) => request(`/api/runs/${enc(id)}`, { method: 'DELETE' }),
  /** One page of curve points after seq `after`: {points, more} (more: another page is waiting). */
  curves: async (id, after = 0, opts) => {
    const body = await request(`/api/runs/${enc(id)}/curves?after=${enc(after)}`, opts);
    return { points: listOf(body, 'points', 'curves'), more: Boolean(body?.more) };
  },
  model: (id, trial, opts) => request(`/api/runs/${enc(id)}/model?trial=${enc(trial)}`, opts),
  predict: (id, trial, x, opts) => request(`/api/runs/${enc(id)}/predict`, { method: 'POST', body: { trial, x }, ...opts }),
  file: (id, name, opts) => fetchText(`/api/runs/${enc(id)}/${enc(name)}`, opts),
  sweeps: async ({ limit = 100, offset = 0 } = {}) =>
    listOf(await request(`/api/sweeps?limit=${enc(limit)}&offset=${enc(offset)}`), 'sweeps'),
  sweep: (id, opts) => request(`/api/sweeps/${enc(id)}`, opts),
  /** {config, grid: {key: [values]} | random: {samples, ranges: {key: range}}, rank}: 202 {id, cells}. */
  createSweep: (spec) => request('/api/sweeps', { method: 'POST', body: spec }),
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
