#!/usr/bin/env python3
# Usage: cargo +nightly rustdoc -p shellsph --lib --all-features -- -Z unstable-options
#        --output-format json; python3 .ci/count_public_api.py target/doc/shellsph.json [names]
"""Count the public API of a crate from rustdoc JSON (nightly):
modules, items (fn/struct/enum/trait/const/type/static/macro + inherent methods,
assoc consts, variants, trait items), and pub struct fields, each item once
(re-exports resolved to their target)."""
import json, sys, collections
d = json.load(open(sys.argv[1]))
idx = d['index']; root = d['root']
seen = set(); c = collections.Counter(); names = []
def kind(it): return list(it['inner'].keys())[0] if isinstance(it['inner'], dict) else it['inner']
def visit(iid, path):
    iid = str(iid)
    if iid in seen or iid not in idx: return
    seen.add(iid)
    it = idx[iid]; k = kind(it); inner = it['inner'][k]
    name = it.get('name') or ''
    p = path + [name] if name else path
    if k == 'module':
        c['module'] += 1
        for ch in inner['items']: visit(ch, p)
    elif k == 'use':
        if inner.get('id') is not None and not inner.get('is_glob'):
            visit(inner['id'], path)
        elif inner.get('is_glob') and inner.get('id') is not None:
            visit(inner['id'], path)
    elif k in ('struct', 'enum', 'union'):
        c[k] += 1; names.append('::'.join(p))
        if k == 'struct':
            kk = inner['kind']
            if isinstance(kk, dict) and 'plain' in kk:
                for f in kk['plain']['fields']:
                    c['field'] += 1
            elif isinstance(kk, dict) and 'tuple' in kk:
                for f in kk['tuple']:
                    if f is not None: c['field'] += 1
        if k == 'enum':
            for v in inner['variants']:
                c['variant'] += 1
                vi = idx[str(v)]['inner']['variant']
                vk = vi['kind']
                if isinstance(vk, dict) and 'struct' in vk:
                    c['field'] += len(vk['struct']['fields'])
        for im in inner['impls']:
            imi = idx[str(im)]['inner']['impl']
            if imi['trait'] is None and not imi.get('is_synthetic') and imi.get('blanket_impl') is None:
                for m in imi['items']:
                    mk = kind(idx[str(m)])
                    c['method' if mk == 'function' else mk] += 1
    elif k == 'trait':
        c['trait'] += 1; names.append('::'.join(p))
        c['trait_item'] += len(inner['items'])
    else:
        c[k] += 1; names.append('::'.join(p))
visit(root, [])
items = sum(v for k, v in c.items() if k not in ('module', 'field'))
print(f"modules {c['module']}  items {items}  pub fields {c['field']}")
print(dict(c))
if len(sys.argv) > 2:
    print('\n'.join(sorted(names)))
