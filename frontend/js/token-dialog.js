// The access token dialog (index.html #token-dialog) that api.js calls on a 401. Once the user
// dismisses it, requests that need a token fail quietly (no dialog every poll) until the top bar's
// "Enter access token" button asks again.

const $ = (id) => document.getElementById(id);

export class TokenDialog {
  /** @param {() => void} onRetry called when the top bar's button is used (after allowing the dialog again) */
  constructor(onRetry) {
    this.declined = false;
    this.dialog = $('token-dialog');
    this.input = $('token-input');
    this.button = $('token-button');
    this.button.addEventListener('click', () => {
      this.declined = false;
      onRetry();
    });
  }

  /** Asks for a token (api.js setTokenAsker): resolves to it, or null when the user gives up. */
  ask(rejected) {
    if (this.declined) return Promise.resolve(null);
    $('token-text').textContent = rejected
      ? 'The server did not accept that token. Enter it again; it is kept for this tab only.'
      : 'This server was started with --token. Enter it to continue; it is kept for this tab only.';
    this.input.value = '';
    return new Promise((resolve) => {
      const done = () => {
        this.dialog.removeEventListener('close', done);
        const token = this.dialog.returnValue === 'ok' && this.input.value ? this.input.value : null;
        this.declined = !token;
        this.button.hidden = Boolean(token);
        resolve(token);
      };
      this.dialog.addEventListener('close', done);
      this.dialog.returnValue = '';
      this.dialog.showModal();
      this.input.focus();
    });
  }
}
