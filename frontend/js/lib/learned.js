// The values a finished run's trials learned with (backend/experiment/auto_values.hpp): for each key
// of the config's online section that may name a rule ("auto"), the number each trial resolved it to,
// which its trial rows (GET /api/runs/{id} `trials`, the rows of trials.csv) carry under the key's own
// name, beside whether the run's config left it to the rule. Pure (unit tested); run-view.js draws it.

import { configValue } from './config.js';
import { formatMetric } from './sci.js';

const DIGITS = 4;

/** The config section whose rule-or-number keys the trial rows (and model.json's "online") carry by their last name. */
const SECTION = 'online.';

/**
 * The rows of the "values learned with" table of `run` (with its resolved `config` and `trials`),
 * in the schema's order: [{key, label, rule: the rule its config names ("auto") or null when it sets
 * a number, first: trial 0's value, min, max, firstText, rangeText: "min … max", null when every
 * trial learned with the same}]; the texts to DIGITS significant digits. A key is left out when some
 * trial row lacks its number (a run from before the rows carried them has none: then []).
 * @param {object | null} fields the form's field list (lib/config.js fieldsFromSchema); null before it loads
 */
export function learnedValues(fields, run) {
  const trials = Array.isArray(run?.trials) ? run.trials : [];
  if (!fields || trials.length === 0) return [];
  const first = trials.find((t) => t.trial === 0) ?? trials[0];
  const rows = [];
  for (const field of fields.fields) {
    if (field.type !== 'number_or_rule' || !field.key.startsWith(SECTION)) continue;
    const column = field.key.slice(SECTION.length);
    const values = trials.map((t) => t[column]);
    if (!values.every((v) => typeof v === 'number' && Number.isFinite(v))) continue;
    const given = configValue(fields, run.config ?? {}, field);
    const [min, max] = [Math.min(...values), Math.max(...values)];
    rows.push({
      key: field.key,
      label: field.label,
      rule: field.alternatives.includes(given) ? given : null,
      first: first[column],
      min,
      max,
      firstText: formatMetric(first[column], DIGITS),
      rangeText: min === max ? null : `${formatMetric(min, DIGITS)} … ${formatMetric(max, DIGITS)}`,
    });
  }
  return rows;
}
