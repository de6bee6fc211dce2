// The DOM of one run-form field from the field list (lib/config.js fieldsFromSchema): its label,
// control, hint and the ids, names, data-key and data-testid attributes the browser tests and the
// error display use. The dataset field (with its upload) is built by form.js.

import { el } from './dom.js';
import { parseNumber, formatNumber, valueToSlider, sliderToValue } from './lib/sci.js';
import { NUMBER_MODE } from './lib/config.js';

/** The element id of a key's control: "online.window" → "f-online-window". */
export const idFor = (key) => `f-${key.replace(/[^a-z0-9]+/gi, '-')}`;

const textInput = (inputmode, attrs) => el('input', { type: 'text', inputmode, autocomplete: 'off', spellcheck: 'false', ...attrs });

/**
 * Builds `field`: {root (the .field element), controls: [[key, control]]} — one control per key it
 * holds (init_model also holds init_model.trial). A control is an element, or for a number that may
 * also name a rule (number_or_rule: one of its alternatives, "auto", …) {mode (the menu), number
 * (the text beside it), field, focus()}. `buildDataset(root, field, attrs)` builds the dataset
 * control; `onSlider(key)` is called when a threshold's slider moves.
 */
export function buildField(field, { buildDataset, onSlider }) {
  const id = idFor(field.key);
  const hintId = `${id}-hint`;
  const root = el('div', { class: `field field-${field.type}`, 'data-field': field.key, 'data-methods': field.methods?.join(' ') });
  const described = field.help ? { 'aria-describedby': hintId } : {};
  const common = { id, name: field.key, 'data-key': field.key, ...(field.testid ? { 'data-testid': field.testid } : {}), ...described };
  const label = () => el('label', { for: id }, field.label);
  const controls = [];
  let control;
  switch (field.type) {
    case 'bool':
      control = el('input', { type: 'checkbox', ...common });
      root.classList.add('field-check');
      root.append(el('label', { class: 'check', for: id }, control, el('span', {}, field.label)));
      break;
    case 'enum':
      control = el('select', common, ...field.options.map(([value, text]) => el('option', { value }, text)));
      root.append(label(), control);
      break;
    case 'int':
    case 'number':
      control = textInput(field.type === 'int' ? 'numeric' : 'decimal', common);
      root.append(label(), control);
      break;
    case 'sci':
      control = buildSci(root, field, common, label(), () => onSlider(field.key));
      break;
    case 'dataset':
      control = buildDataset(root, field, common);
      break;
    case 'dataset_test':
    case 'column':
      control = el('select', common);
      root.append(label(), control);
      break;
    case 'number_or_rule': {
      const mode = el('select', { id, 'data-key': field.key, 'aria-label': field.label, ...described },
        ...field.options.map(([value, text]) => el('option', { value }, text)),
        el('option', { value: NUMBER_MODE }, 'a number…'));
      const number = el('input', { id: `${id}-number`, type: 'text', inputmode: 'decimal', 'data-key': field.key,
        'aria-label': `${field.label} value`, hidden: true, autocomplete: 'off' });
      mode.addEventListener('change', () => { number.hidden = mode.value !== NUMBER_MODE; if (!number.hidden) number.focus(); });
      control = { mode, number, field, focus: () => (mode.value === NUMBER_MODE ? number : mode).focus() };
      root.append(label(), el('div', { class: 'inline-pair' }, mode, number));
      break;
    }
    case 'init_model': {
      const run = el('select', { id, 'data-key': 'init_model', 'data-testid': 'init-model', ...described },
        el('option', { value: '' }, 'None: a fresh model'));
      const trialId = `${id}-trial`;
      const trial = el('input', { id: trialId, type: 'text', inputmode: 'numeric', 'data-key': 'init_model.trial',
        'data-testid': 'init-model-trial', autocomplete: 'off' });
      controls.push(['init_model.trial', trial]);
      control = run;
      root.append(el('label', { for: id }, 'Finished run'), run,
        el('label', { for: trialId, class: 'sub-label' }, 'Its trial'), trial);
      break;
    }
    default:
      throw new Error(`unknown field type ${field.type}`);
  }
  if (field.help) root.append(el('p', { class: 'hint', id: hintId }, field.help));
  controls.unshift([field.key, control]);
  return { root, controls };
}

/** A number typed in scientific notation with a log10 slider beside it (a threshold). */
function buildSci(root, field, common, label, onSlider) {
  const control = textInput('decimal', common);
  const { min, max } = field.slider;
  const slider = el('input', {
    type: 'range', min: String(min), max: String(max), step: '1',
    'aria-label': `${field.label}, log10 scale`, 'data-slider-for': field.key,
    ...(field.testid ? { 'data-testid': `${field.testid}-slider` } : {}),
  });
  const exponent = el('output', { class: 'exponent', for: common.id });
  const sync = () => {
    const v = parseNumber(control.value);
    if (!Number.isNaN(v)) slider.value = String(Math.round(valueToSlider(v, min, max)));
    exponent.textContent = Number.isNaN(v) ? '' : v > 0 ? `10^${Math.log10(v).toFixed(1).replace(/\.0$/, '')}` : '0';
  };
  control.addEventListener('input', sync);
  slider.addEventListener('input', () => {
    control.value = formatNumber(sliderToValue(slider.value));
    onSlider();
    sync();
  });
  control.syncSlider = sync;
  root.append(label, el('div', { class: 'sci-row' }, control, exponent), slider);
  return control;
}
