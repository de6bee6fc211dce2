// The run form, built from the config schema's field list (lib/config.js fieldsFromSchema): every
// key the schema shows, the common ones up front and the rest in folded groups, a preset menu, the
// profile whose defaults the keys left alone take, dataset upload, and the browser's and the
// server's field errors next to their fields.

import { configToValues, valuesToConfig, givenKeys, fieldForError, describeConfig, ruleControlState, ruleControlValue } from './lib/config.js';
import { api, ApiError } from './api.js';
import { el, clear } from './dom.js';
import { formatNumber } from './lib/sci.js';
import { buildField, idFor } from './form-fields.js';
import { SweepFields } from './sweep-form.js';
import { sweepErrorTarget } from './lib/sweep.js';
import { presetGroups } from './lib/presets.js';

const PRESET_HINT = 'The configurations of the thesis’ Tables 6.1–6.5 and of the continual-learning suite (task × method)';

export class RunForm {
  /**
   * @param {HTMLFormElement} form
   * @param {object} fields the field list of the served schema (lib/config.js fieldsFromSchema)
   * @param {{onSubmitted(id, config), onSweepSubmitted(id, cells), onDatasetChange(name), onUploaded(name),
   *          notify(text, kind)}} hooks
   */
  constructor(form, fields, hooks) {
    this.form = form;
    this.fields = fields;
    this.hooks = hooks;
    this.inputs = new Map(); // key → the element holding its value
    this.fieldRoots = new Map(); // key → the .field element (errors go there)
    this.edited = new Set(); // the keys the user or the preset set: a change of profile leaves them alone
    this.presets = [];
    this.datasets = []; // GET /api/datasets: the built-ins (with their titles), then the uploads
    this.finishedRuns = [];
    this.columnNames = ['x'];
    this.build();
    this.setValues(configToValues(fields, {}));
  }

  // ---------------------------------------------------------------- building

  build() {
    const form = this.form;
    form.noValidate = true;
    clear(form);

    // Preset menu.
    this.presetSelect = el('select', { id: 'f-preset', 'data-testid': 'preset' },
      el('option', { value: '' }, 'Defaults (the profile’s)'));
    form.append(el('div', { class: 'field preset-field' },
      el('label', { for: 'f-preset' }, 'Preset'),
      this.presetSelect,
      el('p', { class: 'hint', id: 'f-preset-hint' }, PRESET_HINT)));
    this.presetSelect.addEventListener('change', () => this.applyPreset(this.presetSelect.value));

    this.formError = el('div', { class: 'form-error', role: 'alert', hidden: true });
    form.append(this.formError);

    for (const group of this.fields.groups) {
      const body = el('div', { class: 'group-body' });
      for (const field of this.fields.fields) if (field.group === group.id) body.append(this.addField(field));
      if (group.open) {
        form.append(el('fieldset', { class: 'group group-common' }, el('legend', {}, group.title), body));
      } else {
        const note = group.methods ? el('span', { class: 'group-methods' }, group.methods.map((m) => this.methodName(m)).join(', ')) : null;
        const details = el('details', { class: 'group', 'data-group': group.id, 'data-methods': group.methods?.join(' ') },
          el('summary', {}, el('span', {}, group.title), note), body);
        form.append(details);
      }
    }

    this.sweep = new SweepFields(this.fields, () => this.labelSubmit());
    form.append(this.sweep.element);

    this.submitButton = el('button', { type: 'submit', class: 'primary', 'data-testid': 'start-run' }, 'Start run');
    this.resetButton = el('button', { type: 'button', class: 'ghost' }, 'Reset');
    form.append(el('div', { class: 'form-actions' }, this.submitButton, this.resetButton));
    this.resetButton.addEventListener('click', () => {
      this.presetSelect.value = '';
      this.edited.clear();
      this.setValues(configToValues(this.fields, {}));
      this.clearErrors();
      this.hooks.onDatasetChange?.(this.value('dataset'));
    });
    // What the user changes is theirs: a change of profile leaves it alone.
    const edit = (event) => {
      const key = event.target?.dataset?.key ?? event.target?.dataset?.sliderFor;
      if (key && this.inputs.has(key)) this.edited.add(key);
      return key;
    };
    form.addEventListener('change', (event) => {
      const key = edit(event);
      if (key === 'method') this.markMethod();
      if (key === 'profile') this.applyProfile(this.value('profile'));
    });
    form.addEventListener('submit', (event) => {
      event.preventDefault();
      this.submit();
    });
    // An edit clears that field's error.
    form.addEventListener('input', (event) => {
      const key = edit(event);
      if (key) this.clearError(key);
    });
  }

  /** Builds a field and registers its controls; returns its root element. */
  addField(field) {
    const { root, controls } = buildField(field, {
      buildDataset: (r, f, attrs) => this.buildDataset(r, f, attrs),
      onSlider: (key) => this.clearError(key),
    });
    for (const [key, control] of controls) {
      this.inputs.set(key, control);
      this.fieldRoots.set(key, root);
    }
    const control = controls[0][1];
    if (field.type === 'dataset_test') this.testSelect = control;
    if (field.type === 'column') this.columnSelect = control;
    if (field.type === 'init_model') this.initRunSelect = control;
    return root;
  }

  /** A method as the form names it: its option's text in the method menu. */
  methodName(method) {
    return this.fields.byKey.get('method').options.find(([value]) => value === method)?.[1] ?? method;
  }

  /** The profile's defaults for every key the user (or the preset) has not set; a chosen dataset keeps its parts. */
  applyProfile(profile) {
    const datasetChosen = this.edited.has('dataset');
    const keep = (key) => key === 'profile' || this.edited.has(key) || (datasetChosen && key.startsWith('dataset.'));
    const defaults = Object.entries(configToValues(this.fields, { profile }));
    this.setValues(Object.fromEntries(defaults.filter(([key]) => !keep(key))));
    if (!this.edited.has('dataset')) this.hooks.onDatasetChange?.(this.value('dataset'));
    this.renderTestOptions();  // what a dataset without a test set is tested on depends on the profile
  }

  buildDataset(root, field, common) {
    const select = el('select', common);
    this.datasetSelect = select;
    select.addEventListener('change', () => {
      this.syncDatasetDependents();
      this.hooks.onDatasetChange?.(select.value);
    });
    root.append(el('label', { for: common.id }, field.label), select);

    // Upload: a CSV with a header row and numeric columns, the last `outputs` ones the targets.
    const file = el('input', { type: 'file', id: 'f-upload-file', accept: '.csv,text/csv', 'data-testid': 'dataset-upload' });
    const name = el('input', { type: 'text', id: 'f-upload-name', autocomplete: 'off', spellcheck: 'false',
      placeholder: 'name', 'data-testid': 'dataset-upload-name', 'data-key': 'upload.name' });
    const outputs = el('input', { type: 'text', id: 'f-upload-outputs', inputmode: 'numeric', value: '1',
      'data-testid': 'dataset-upload-outputs', 'data-key': 'upload.outputs' });
    const button = el('button', { type: 'button', class: 'secondary', 'data-testid': 'dataset-upload-submit' }, 'Upload');
    const status = el('p', { class: 'hint', role: 'status' });
    file.addEventListener('change', () => {
      const f = file.files?.[0];
      if (f && !name.value) name.value = f.name.replace(/\.csv$/i, '').replace(/[^A-Za-z0-9_.-]+/g, '_').slice(0, 64);
      this.clearError('upload');
    });
    button.addEventListener('click', () => this.upload(file, name, outputs, button, status));
    const upload = el('details', { class: 'upload' },
      el('summary', {}, 'Upload a CSV…'),
      el('div', { class: 'upload-body', 'data-field': 'upload' },
        el('label', { for: 'f-upload-file' }, 'CSV file (header row, numeric columns)'), file,
        el('div', { class: 'inline-pair' },
          el('div', {}, el('label', { for: 'f-upload-name' }, 'Name'), name),
          el('div', { class: 'narrow' }, el('label', { for: 'f-upload-outputs' }, 'Outputs'), outputs)),
        button, status));
    this.uploadRoot = upload.querySelector('.upload-body');
    this.fieldRoots.set('upload', this.uploadRoot);
    root.append(upload);
    this.renderDatasetOptions();
    return select;
  }

  async upload(file, name, outputs, button, status) {
    this.clearError('upload');
    const f = file.files?.[0];
    if (!f) return this.showError('upload', 'Choose a CSV file first.');
    if (!name.value.trim()) return this.showError('upload', 'Give the dataset a name.');
    button.disabled = true;
    status.textContent = `Uploading ${f.name}…`;
    try {
      const text = await f.text();
      const { name: uploaded } = await api.uploadDataset(name.value.trim(), outputs.value.trim() || '1', text);
      status.textContent = `Uploaded “${uploaded}”.`;
      await this.hooks.onUploaded?.(uploaded);
      this.datasetSelect.value = uploaded;
      this.syncDatasetDependents();
      this.hooks.onDatasetChange?.(this.datasetSelect.value);
      file.value = '';
      name.value = '';
    } catch (error) {
      status.textContent = '';
      this.showError('upload', error.message);
    } finally {
      button.disabled = false;
    }
  }

  /** Dims the fields and groups the chosen method does not use (they stay editable and are sent). */
  markMethod() {
    const method = this.value('method');
    for (const node of this.form.querySelectorAll('[data-methods]')) {
      const unused = !node.dataset.methods.split(' ').includes(method);
      node.classList.toggle('unused', unused);
      if (unused) node.title = `Not used by method ${this.methodName(method)}`;
      else node.removeAttribute('title');
    }
  }

  // ---------------------------------------------------------------- options from the server

  setPresets(presets) {
    this.presets = presets;
    const select = this.presetSelect;
    const current = select.value;
    clear(select);
    select.append(el('option', { value: '' }, 'Defaults (the profile’s)'));
    for (const { label, presets: list } of presetGroups(presets)) {
      select.append(el('optgroup', { label }, ...list.map((p) => el('option', { value: p.name, title: p.name }, p.title ?? p.name))));
    }
    if ([...select.options].some((o) => o.value === current)) select.value = current;
  }

  applyPreset(name) {
    const preset = this.presets.find((p) => p.name === name);
    const config = preset ? preset.config : {};
    const keep = ['trials', 'seed', 'threads'].filter((key) => config[key] === undefined);
    const kept = keep.map((key) => [key, this.value(key)]);
    const edited = new Set([...givenKeys(this.fields, config), ...keep.filter((key) => this.edited.has(key))]);
    this.setValues(configToValues(this.fields, config));
    // A preset describes a configuration; how many trials to spend on it stays the user's choice
    // unless the preset names it.
    for (const [key, value] of kept) this.setValue(key, value);
    this.edited = edited;
    this.clearErrors();
    this.hooks.onDatasetChange?.(this.value('dataset'));
    const hint = this.form.querySelector('#f-preset-hint');
    if (hint) hint.textContent = preset ? `${preset.title} — fills the form; edit anything before starting` : PRESET_HINT;
  }

  /** Datasets from GET /api/datasets: names or {name, builtin, title, outputs, ...}. */
  setDatasets(list) {
    const seen = new Set();
    const all = [];
    for (const item of list) {
      const d = typeof item === 'string' ? { name: item } : item;
      if (!d?.name || seen.has(d.name)) continue;
      seen.add(d.name);
      all.push(d);
    }
    this.datasets = all;
    this.renderDatasetOptions();
  }

  renderDatasetOptions() {
    const select = this.datasetSelect;
    const current = select.value || 'sine';
    clear(select);
    const builtins = el('optgroup', { label: 'Built-in' });
    const uploaded = el('optgroup', { label: 'Uploaded' });
    for (const d of this.datasets) {
      const meta = d.builtin ? '' : [d.rows !== undefined ? `${d.rows} rows` : '', d.outputs > 1 ? `${d.outputs} outputs` : ''].filter(Boolean).join(', ');
      (d.builtin ? builtins : uploaded).append(el('option', { value: d.name }, d.title ?? (meta ? `${d.name} (${meta})` : d.name)));
    }
    select.append(builtins);
    if (uploaded.children.length > 0) select.append(uploaded);
    const missing = this.datasets.length > 0 ? `${current} (not on this server)` : current; // before the list has loaded
    if (![...select.options].some((o) => o.value === current)) select.append(el('option', { value: current }, missing));
    select.value = current;
    this.renderTestOptions();
  }

  renderTestOptions() {
    const select = this.testSelect;
    if (!select) return;
    const current = select.value || 'default';
    clear(select);
    const name = this.datasetSelect?.value ?? 'sine';
    const d = this.datasets.find((x) => x.name === name);
    const profile = this.fields.profiles.find((p) => p.name === (this.value('profile') || this.fields.profile));
    const holdout = profile?.untestedHoldout ?? 0;
    select.append(el('option', { value: 'default' },
      d?.test_set ? `Its own test set (${d.test_rows} points)`
        : holdout > 0 ? `A holdout of ${formatNumber(100 * holdout)} % of its rows (the profile’s)`
          : 'Its training points (the profile’s, as the thesis for Nelson)'));
    select.append(el('option', { value: 'train' }, 'Its training points'));
    select.append(el('option', { value: 'fraction' }, 'Hold out a fraction of it'));
    for (const d of this.datasets) if (!d.builtin && d.name !== name) select.append(el('option', { value: `named:${d.name}` }, `Uploaded: ${d.name}`));
    if (![...select.options].some((o) => o.value === current)) select.append(el('option', { value: current }, current.replace('named:', 'Uploaded: ')));
    select.value = current;
  }

  /** The dataset's number of outputs (a built-in's own, an upload's stored one) goes into dataset.outputs. */
  syncDatasetDependents() {
    const d = this.datasets.find((x) => x.name === this.datasetSelect.value);
    if (d && Number.isInteger(d.outputs)) this.setValue('dataset.outputs', String(d.outputs));
    this.renderTestOptions();
  }

  /** The input names of the chosen dataset (for the split column menu). */
  setColumns(names) {
    this.columnNames = names?.length ? names : ['x'];
    this.renderColumns(this.columnSelect.value || '0');
  }

  renderColumns(current) {
    const select = this.columnSelect;
    clear(select);
    this.columnNames.forEach((n, i) => select.append(el('option', { value: String(i) }, `${i}: ${n}`)));
    if (![...select.options].some((o) => o.value === String(current))) select.append(el('option', { value: String(current) }, `${current}`));
    select.value = String(current);
  }

  /** Finished runs, for init_model. */
  setFinishedRuns(runs) {
    const select = this.initRunSelect;
    const current = select.value;
    const key = runs.map((r) => r.id).join(',');
    if (key === this.finishedKey) return;
    this.finishedKey = key;
    clear(select);
    select.append(el('option', { value: '' }, 'None: a fresh model'));
    for (const r of runs) select.append(el('option', { value: String(r.id) }, `#${r.id} ${describeConfig(r.config)}`));
    if (current && ![...select.options].some((o) => o.value === current)) select.append(el('option', { value: current }, `#${current}`));
    select.value = current;
  }

  // ---------------------------------------------------------------- values

  value(key) {
    const control = this.inputs.get(key);
    if (!control) return undefined;
    if (control.mode) return ruleControlValue({ mode: control.mode.value, number: control.number.value });
    if (control.type === 'checkbox') return control.checked;
    return control.value;
  }

  setValue(key, value) {
    const control = this.inputs.get(key);
    if (!control) return;
    if (control.mode) {
      // A rule keeps the number last typed behind it, for when the user goes back to a number.
      const { mode, number } = ruleControlState(control.field, value);
      control.mode.value = mode;
      control.number.hidden = number === undefined;
      if (number !== undefined) control.number.value = number;
    } else if (control.type === 'checkbox') {
      control.checked = Boolean(value);
    } else if (control === this.columnSelect) {
      this.renderColumns(String(value));
    } else if (control.tagName === 'SELECT' && ![...control.options].some((o) => o.value === String(value))) {
      control.append(el('option', { value: String(value) }, String(value)));
      control.value = String(value);
    } else {
      control.value = value;
    }
    control.syncSlider?.();
  }

  values() {
    const out = {};
    for (const key of this.inputs.keys()) out[key] = this.value(key);
    return out;
  }

  setValues(values) {
    // The dataset first: the test-set menu depends on it.
    if ('dataset' in values) {
      this.setValue('dataset', values.dataset);
      this.renderTestOptions();
    }
    for (const [key, value] of Object.entries(values)) if (key !== 'dataset') this.setValue(key, value);
    this.markMethod();
  }

  /** The config the form describes: {config, errors}. */
  config() {
    return valuesToConfig(this.fields, this.values());
  }

  // ---------------------------------------------------------------- errors

  clearErrors() {
    for (const key of this.fieldRoots.keys()) this.clearError(key);
    this.formError.hidden = true;
    clear(this.formError);
  }

  clearError(key) {
    const root = this.fieldRoots.get(key);
    if (!root) return;
    const controls = root.querySelectorAll('[aria-invalid]');
    // Only this key's controls: a field can hold two keys (init_model and its trial).
    for (const c of controls) if (c.dataset.key === key || key === 'upload') c.removeAttribute('aria-invalid');
    root.querySelectorAll(`.field-error[data-error-for="${CSS.escape(key)}"]`).forEach((e) => e.remove());
    if (!root.querySelector('.field-error')) root.classList.remove('has-error');
  }

  /** Shows `message` next to the field of config path `field`; returns whether a field took it. */
  showError(field, message) {
    const key = field === 'upload' ? 'upload' : fieldForError(this.fields, field);
    const root = key && this.fieldRoots.get(key);
    if (!root) {
      this.formError.hidden = false;
      this.formError.append(el('p', { 'data-testid': 'field-error' }, field ? `${field}: ${message}` : message));
      return false;
    }
    this.clearError(key);
    const errorId = `${idFor(key)}-error`;
    const error = el('p', { class: 'field-error', id: errorId, 'data-testid': 'field-error', 'data-error-for': key, 'data-field': field }, message);
    root.classList.add('has-error');
    root.append(error);
    // The visible control of the key, its typed number before its menu (number_or_rule).
    const shown = `[data-key="${CSS.escape(key)}"]:not([hidden])`;
    const control = root.querySelector(`input${shown}`) ?? root.querySelector(shown) ?? root.querySelector('input, select');
    if (control) {
      control.setAttribute('aria-invalid', 'true');
      const described = new Set((control.getAttribute('aria-describedby') ?? '').split(' ').filter(Boolean));
      described.add(errorId);
      control.setAttribute('aria-describedby', [...described].join(' '));
    }
    // Unfold the group that holds it.
    const details = root.closest('details.group');
    if (details) details.open = true;
    return true;
  }

  focusFirstError() {
    const error = this.form.querySelector('.field-error, .form-error:not([hidden]) p');
    const root = error?.closest('.field, .upload-body, .sweep-row');
    const control = root?.querySelector('[aria-invalid="true"]') ?? root?.querySelector('input, select');
    control?.focus({ preventScroll: true });
    error?.scrollIntoView({ block: 'center' });
  }

  // ---------------------------------------------------------------- submit

  /** "Start run", or "Start sweep (N cells)" when the sweep section varies a key. */
  labelSubmit() {
    if (!this.submitButton) return;
    const { cells } = this.sweep.spec();
    this.submitButton.textContent = this.sweep.active() ? `Start sweep (${cells} ${cells === 1 ? 'cell' : 'cells'})` : 'Start run';
  }

  async submit() {
    this.clearErrors();
    this.sweep.clearErrors();
    const { config, errors } = this.config();
    const sweeping = this.sweep.active();
    const sweep = this.sweep.spec();
    for (const e of sweeping ? sweep.errors : []) this.sweep.showError(e.key, e.message);
    if (errors.length > 0 || (sweeping && sweep.errors.length > 0)) {
      for (const e of errors) this.showError(e.field, e.message);
      this.focusFirstError();
      return;
    }
    this.submitButton.disabled = true;
    this.submitButton.textContent = 'Starting…';
    try {
      if (sweeping) {
        const result = await api.createSweep({ config, [sweep.kind]: sweep[sweep.kind], rank: sweep.rank });
        this.hooks.onSweepSubmitted?.(result.id, result.cells);
      } else {
        const result = await api.createRun(config);
        this.hooks.onSubmitted?.(result.id, config);
      }
    } catch (error) {
      if (error instanceof ApiError && (error.status === 400 || error.status === 404 || error.status === 409 || error.status === 413)) {
        this.showServerError(error, sweeping);
        this.focusFirstError();
      } else {
        this.showError(null, error.message);
      }
    } finally {
      this.submitButton.disabled = false;
      this.labelSubmit();
    }
  }

  /** A 4xx's message next to its field: a run's config key, or a sweep's config key, row, samples or rank. */
  showServerError(error, sweeping) {
    if (!sweeping) return this.showError(error.field, error.message);
    const place = sweepErrorTarget(error.field);
    if (place.target === 'config') return this.showError(place.field, error.message);
    if ((place.target === 'grid' || place.target === 'range') && this.sweep.showError(place.key, error.message)) return true;
    if ((place.target === 'rank' || place.target === 'samples') && this.sweep.showError(place.target, error.message)) return true;
    return this.showError(null, error.message);
  }
}
