// What the server keeps: maps, plans and simulations, newest first, each with "show" and
// "delete". Deleting a map that is drawn leaves it drawn until something replaces it.
import { el } from './dom.js';
import { describeError } from './errors.js';
import { formatCount, formatNumber } from './format.js';

const KINDS = [
  { key: 'maps', title: 'maps',
    list: (api) => api.get('srm'), remove: (api, id) => api.del(`srm/${encodeURIComponent(id)}`),
    label: (m) => `${m.id.slice(0, 8)} ${m.params?.chain_tip ?? ''} ${formatCount(m.params?.samples ?? 0)} · ${m.state}` },
  { key: 'plans', title: 'plans',
    list: (api) => api.get('plans'), remove: (api, id) => api.del(`plans/${encodeURIComponent(id)}`),
    label: (p) => `${p.id.slice(0, 8)} ${p.status}${p.feasible === false ? ' (limits exceeded)' : ''}` +
      `${p.release_speed !== undefined ? ` · ${formatNumber(p.release_speed, 2)} m/s` : ''}` },
  { key: 'simulations', title: 'simulations',
    list: (api) => api.get('simulations'), remove: (api, id) => api.del(`simulations/${encodeURIComponent(id)}`),
    label: (s) => `${s.id.slice(0, 8)} ${s.state}${s.params?.plan ? ` · plan ${String(s.params.plan).slice(0, 8)}` : ''}` },
];

export class StoredPanel {
  // onShow(kind, id): kind is 'maps' | 'plans' | 'simulations'.
  constructor(root, { api, onShow, onDeleted }) {
    this.api = api;
    this.onShow = onShow;
    this.onDeleted = onDeleted;
    this.lists = new Map();
    this.error = el('div', { class: 'form-error', role: 'alert', id: 'stored-error' });
    const refresh = el('button', { type: 'button', id: 'stored-refresh', text: 'Refresh', onclick: () => this.refresh() });
    root.append(el('div', { class: 'row' }, refresh), this.error);
    for (const k of KINDS) {
      const list = el('ul', { class: 'stored-list', id: `stored-${k.key}`, 'aria-label': `stored ${k.title}` });
      this.lists.set(k.key, list);
      root.append(el('h4', { text: k.title }), list);
    }
  }

  async refresh() {
    this.error.textContent = '';
    await Promise.all(KINDS.map(async (k) => {
      const list = this.lists.get(k.key);
      try {
        const items = (await k.list(this.api))?.[k.key] ?? [];
        list.replaceChildren(...(items.length ? items.map((it) => this.item(k, it)) : [el('li', { class: 'info', text: 'none' })]));
      } catch (e) {
        this.error.textContent = `${k.title}: ${describeError(e)}`;
      }
    }));
  }

  item(k, it) {
    const show = el('button', { type: 'button', class: 'small', text: 'show', 'aria-label': `show ${k.title.slice(0, -1)} ${it.id}`,
      disabled: (k.key !== 'plans' && it.state !== 'done') || (k.key === 'plans' && !it.id),
      onclick: () => this.onShow?.(k.key, it.id) });
    const del = el('button', { type: 'button', class: 'small danger', text: 'delete', 'aria-label': `delete ${k.title.slice(0, -1)} ${it.id}`,
      onclick: () => this.remove(k, it.id) });
    return el('li', { dataset: { id: it.id } }, el('span', { class: 'stored-label', text: k.label(it) }), show, del);
  }

  async remove(k, id) {
    try {
      await k.remove(this.api, id);
      this.onDeleted?.(k.key, id);
    } catch (e) {
      this.error.textContent = `delete ${id.slice(0, 8)}: ${describeError(e)}`;
    }
    await this.refresh();
  }
}
