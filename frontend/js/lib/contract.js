// Checks on what the server sends (docs/api.md): each reader states the shape it expects and
// throws a ContractError naming the response and the part that differs, so a change on either
// side shows up as a clear message instead of an empty list or a silent default. Pure.

export class ContractError extends Error {
  constructor(message) {
    super(message);
    this.name = 'ContractError';
  }
}

/** How a value is described in a message: its kind and, for scalars, its JSON text (cut short). */
function describe(value) {
  if (value === undefined) return 'nothing';
  if (Array.isArray(value)) return 'an array';
  if (value !== null && typeof value === 'object') return 'an object';
  const text = JSON.stringify(value);
  return text.length > 40 ? `${text.slice(0, 37)}...` : text;
}

/** Throws "<where>: expected <expected>, got <value>". */
export function mismatch(where, expected, value) {
  throw new ContractError(`${where}: expected ${expected}, got ${describe(value)}`);
}

export function expectObject(value, where) {
  if (value === null || typeof value !== 'object' || Array.isArray(value)) mismatch(where, 'an object', value);
  return value;
}

export function expectArray(value, where) {
  if (!Array.isArray(value)) mismatch(where, 'an array', value);
  return value;
}

export function expectString(value, where) {
  if (typeof value !== 'string') mismatch(where, 'a string', value);
  return value;
}

export function expectBoolean(value, where) {
  if (typeof value !== 'boolean') mismatch(where, 'true or false', value);
  return value;
}

export function expectNumber(value, where) {
  if (typeof value !== 'number' || !Number.isFinite(value)) mismatch(where, 'a finite number', value);
  return value;
}

export function expectInteger(value, where) {
  if (!Number.isInteger(value)) mismatch(where, 'an integer', value);
  return value;
}

/** The array at `object[key]`, checked. */
export function arrayAt(object, key, where) {
  return expectArray(expectObject(object, where)[key], `${where}.${key}`);
}
