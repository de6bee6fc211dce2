// Small DOM helpers (no framework). Text is always set as text, never as HTML.

/**
 * Creates an element: el('button', {class: 'primary', type: 'button', hidden: true}, 'Go').
 * Attribute values false/null/undefined are left out, true sets an empty attribute;
 * children are nodes or strings (null and false are skipped).
 */
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attrs)) {
    if (value === false || value === null || value === undefined) continue;
    if (name === 'hidden' && value === true) node.hidden = true;
    else node.setAttribute(name, value === true ? '' : String(value));
  }
  append(node, children);
  return node;
}

function append(node, children) {
  for (const child of children) {
    if (child === null || child === undefined || child === false) continue;
    if (Array.isArray(child)) append(node, child);
    else node.append(child instanceof Node ? child : String(child));
  }
}

export function clear(node) {
  while (node.firstChild) node.firstChild.remove();
}

/** Replaces a node's children. */
export function replaceChildren(node, ...children) {
  clear(node);
  append(node, children);
}
