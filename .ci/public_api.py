#!/usr/bin/env python3
"""The public API of the shellsph library as a sorted text listing, from rustdoc JSON.

    python3 .ci/public_api.py            # build the JSON, compare with .ci/public-api.txt
    python3 .ci/public_api.py --bless    # rewrite .ci/public-api.txt after a deliberate change

Every public item is one line: modules, functions with their signatures, structs with
their public fields, enums with their variants, traits with their items, constants,
type aliases, inherent methods and the trait implementations a user can name (synthetic
auto-trait and blanket implementations are left out), with the attributes that bind
users (`#[non_exhaustive]`, `#[must_use]`, deprecation). A change of any of them changes
the listing, so CI fails until the listing is updated in the same commit: an API change
is always deliberate and visible in review (our stand-in for cargo-semver-checks, which
needs a published baseline).

The JSON comes from the toolchain's own rustdoc (`RUSTC_BOOTSTRAP=1` unlocks its unstable
JSON output on a stable toolchain; no nightly is needed). The counts printed are those of
`.ci/count_public_api.py` (each item once, re-exports resolved to their target).
"""
import collections
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LISTING = os.path.join(ROOT, ".ci", "public-api.txt")


def rustdoc_json():
    env = dict(os.environ, RUSTC_BOOTSTRAP="1")
    target = env.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    subprocess.run(
        ["cargo", "rustdoc", "-p", "shellsph", "--lib", "--all-features", "--quiet", "--",
         "-Z", "unstable-options", "--output-format", "json"],
        cwd=ROOT, env=env, check=True)
    return os.path.join(target, "doc", "shellsph.json")


def kind_of(it):
    inner = it["inner"]
    return next(iter(inner)) if isinstance(inner, dict) else inner


class Api:
    def __init__(self, d):
        self.idx = d["index"]
        self.paths = d.get("paths", {})
        self.lines = []
        self.seen = set()
        self.count = collections.Counter()
        self.public = {}

    # ---- types -------------------------------------------------------------------
    def path_name(self, p):
        # the public path of a crate item, the defining path of another crate's (never
        # the path as the source happens to spell it)
        iid = str(p.get("id"))
        known = self.paths.get(iid)
        if iid in self.public:
            name = self.public[iid]
        elif known:
            name = "::".join(known["path"])
        else:
            name = p.get("path") or p.get("name") or "?"
        return name + self.args(p.get("args"))

    def args(self, a):
        if not a:
            return ""
        if "angle_bracketed" in a:
            ab = a["angle_bracketed"]
            parts = []
            for g in ab.get("args", []):
                if isinstance(g, dict) and "type" in g:
                    parts.append(self.ty(g["type"]))
                elif isinstance(g, dict) and "lifetime" in g:
                    parts.append(g["lifetime"])
                elif isinstance(g, dict) and "const" in g:
                    c = g["const"]
                    parts.append(c.get("expr", "?") if isinstance(c, dict) else str(c))
                else:
                    parts.append(json.dumps(g, sort_keys=True))
            for c in ab.get("constraints", ab.get("bindings", [])):
                binding = c.get("binding", {})
                if isinstance(binding, dict) and "equality" in binding:
                    eq = binding["equality"]
                    val = self.ty(eq["type"]) if "type" in eq else json.dumps(eq, sort_keys=True)
                    parts.append(f"{c['name']} = {val}")
                else:
                    parts.append(f"{c.get('name')}: {json.dumps(binding, sort_keys=True)}")
            return "<" + ", ".join(parts) + ">" if parts else ""
        if "parenthesized" in a:
            p = a["parenthesized"]
            out = "(" + ", ".join(self.ty(t) for t in p.get("inputs", [])) + ")"
            if p.get("output"):
                out += " -> " + self.ty(p["output"])
            return out
        return json.dumps(a, sort_keys=True)

    def bound(self, b):
        if "trait_bound" in b:
            tb = b["trait_bound"]
            mod = tb.get("modifier", "none")
            pre = "?" if mod == "maybe" else ""
            return pre + self.path_name(tb["trait"])
        if "outlives" in b:
            return b["outlives"]
        return json.dumps(b, sort_keys=True)

    def ty(self, t):
        if t is None:
            return "()"
        if isinstance(t, str):
            return t
        k, v = next(iter(t.items()))
        if k == "resolved_path":
            return self.path_name(v)
        if k in ("generic", "primitive"):
            return v
        if k == "borrowed_ref":
            lt = (v.get("lifetime") + " ") if v.get("lifetime") else ""
            mut = "mut " if v.get("is_mutable", v.get("mutable")) else ""
            return f"&{lt}{mut}{self.ty(v['type'])}"
        if k == "raw_pointer":
            mut = "mut" if v.get("is_mutable", v.get("mutable")) else "const"
            return f"*{mut} {self.ty(v['type'])}"
        if k == "slice":
            return f"[{self.ty(v)}]"
        if k == "array":
            return f"[{self.ty(v['type'])}; {v['len']}]"
        if k == "tuple":
            return "(" + ", ".join(self.ty(x) for x in v) + ")"
        if k == "impl_trait":
            return "impl " + " + ".join(self.bound(b) for b in v)
        if k == "dyn_trait":
            parts = [self.path_name(p["trait"]) for p in v.get("traits", [])]
            if v.get("lifetime"):
                parts.append(v["lifetime"])
            return "dyn " + " + ".join(parts)
        if k == "qualified_path":
            tr = self.path_name(v["trait"]) if v.get("trait") else "?"
            return f"<{self.ty(v['self_type'])} as {tr}>::{v['name']}"
        if k == "function_pointer":
            sig = v.get("sig", v.get("decl", {}))
            ins = ", ".join(self.ty(x[1]) for x in sig.get("inputs", []))
            return f"fn({ins}) -> {self.ty(sig.get('output'))}"
        return json.dumps(t, sort_keys=True)

    def generics(self, g):
        if not g:
            return ""
        parts = []
        for p in g.get("params", []):
            k = p["kind"]
            if "type" in k:
                if k["type"].get("is_synthetic", k["type"].get("synthetic")):
                    continue
                bs = k["type"].get("bounds", [])
                parts.append(p["name"] + (": " + " + ".join(self.bound(b) for b in bs) if bs else ""))
            elif "lifetime" in k:
                parts.append(p["name"])
            elif "const" in k:
                parts.append(f"const {p['name']}: {self.ty(k['const']['type'])}")
        out = "<" + ", ".join(parts) + ">" if parts else ""
        preds = []
        for w in g.get("where_predicates", []):
            if "bound_predicate" in w:
                bp = w["bound_predicate"]
                preds.append(self.ty(bp["type"]) + ": " + " + ".join(self.bound(b) for b in bp.get("bounds", [])))
            else:
                preds.append(json.dumps(w, sort_keys=True))
        if preds:
            out += " where " + ", ".join(preds)
        return out

    def signature(self, f):
        sig = f.get("sig", f.get("decl", {}))
        ins = []
        for name, t in sig.get("inputs", []):
            if name == "self":
                ins.append(self.ty(t).replace("Self", "self") if self.ty(t) != "Self" else "self")
            else:
                ins.append(f"{name}: {self.ty(t)}")
        out = sig.get("output")
        ret = f" -> {self.ty(out)}" if out is not None else ""
        header = f.get("header", {})
        pre = ("const " if header.get("is_const", header.get("const")) else "") + \
              ("unsafe " if header.get("is_unsafe", header.get("unsafe")) else "")
        return pre, f"{self.generics(f.get('generics'))}({', '.join(ins)}){ret}"

    # ---- items -------------------------------------------------------------------
    def attrs(self, it):
        out = []
        for a in it.get("attrs", []):
            if isinstance(a, dict) and "must_use" in a:
                reason = (a["must_use"] or {}).get("reason")
                out.append(f'#[must_use = "{reason}"]' if reason else "#[must_use]")
            elif a in ("non_exhaustive", "#[non_exhaustive]") or (isinstance(a, dict) and "non_exhaustive" in a):
                out.append("#[non_exhaustive]")
            elif isinstance(a, str) and ("non_exhaustive" in a or "must_use" in a):
                out.append(a.replace("\n", " "))
        if it.get("deprecation"):
            out.append("#[deprecated]")
        return (" ".join(out) + " ") if out else ""

    def emit(self, what, path, rest="", it=None):
        self.lines.append(f"{what} {self.attrs(it) if it else ''}{path}{rest}")

    def fields(self, ids, path):
        for fid in ids:
            if fid is None:
                continue
            f = self.idx[str(fid)]
            self.count["field"] += 1
            self.emit("field", f"{path}::{f.get('name')}", ": " + self.ty(f["inner"]["struct_field"]), f)

    def impls(self, inner, path):
        for im in inner.get("impls", []):
            imi = self.idx[str(im)]["inner"]["impl"]
            if imi.get("is_synthetic", imi.get("synthetic")) or imi.get("blanket_impl") is not None:
                continue
            if imi.get("trait") is None:
                for m in imi["items"]:
                    mi = self.idx[str(m)]
                    mk = kind_of(mi)
                    self.count["method" if mk == "function" else mk] += 1
                    if mk == "function":
                        pre, sig = self.signature(mi["inner"]["function"])
                        self.emit(f"{pre}method", f"{path}::{mi.get('name')}", sig, mi)
                    elif mk == "assoc_const":
                        ac = mi["inner"]["assoc_const"]
                        self.emit("const", f"{path}::{mi.get('name')}", ": " + self.ty(ac.get("type")), mi)
                    else:
                        self.emit(mk, f"{path}::{mi.get('name')}", "", mi)
            else:
                params, _, preds = self.generics(imi.get("generics")).partition(" where ")
                where = f" where {preds}" if preds else ""
                self.lines.append(
                    f"impl{params} {self.path_name(imi['trait'])} for {self.ty(imi['for'])}{where}")

    def visit(self, iid, path):
        iid = str(iid)
        if iid in self.seen or iid not in self.idx:
            return
        self.seen.add(iid)
        it = self.idx[iid]
        k = kind_of(it)
        inner = it["inner"][k]
        name = it.get("name") or ""
        p = path + [name] if name else path
        full = "::".join(p)
        self.public.setdefault(iid, full)
        if k == "module":
            self.count["module"] += 1
            self.emit("mod", full, "", it)
            for ch in inner["items"]:
                self.visit(ch, p)
        elif k == "use":
            if inner.get("id") is not None:
                self.visit(inner["id"], path)
            else:
                self.lines.append(f"use {'::'.join(path)}::{inner.get('name')} = {inner.get('source')}")
        elif k in ("struct", "union"):
            self.count[k] += 1
            kk = inner["kind"]
            gen = self.generics(inner.get("generics"))
            if isinstance(kk, dict) and "plain" in kk:
                hidden = " (private fields)" if kk["plain"].get("has_stripped_fields", kk["plain"].get("fields_stripped")) else ""
                self.emit(k, full, gen + hidden, it)
                self.fields(kk["plain"]["fields"], full)
            elif isinstance(kk, dict) and "tuple" in kk:
                self.emit(k, full, gen + "(" + ", ".join(
                    "_" if f is None else self.ty(self.idx[str(f)]["inner"]["struct_field"]) for f in kk["tuple"]) + ")", it)
                self.count["field"] += sum(1 for f in kk["tuple"] if f is not None)
            else:
                self.emit(k, full, gen, it)
            self.impls(inner, full)
        elif k == "enum":
            self.count["enum"] += 1
            self.emit("enum", full, self.generics(inner.get("generics")), it)
            for v in inner["variants"]:
                vit = self.idx[str(v)]
                self.count["variant"] += 1
                vk = vit["inner"]["variant"]["kind"]
                vpath = f"{full}::{vit['name']}"
                if isinstance(vk, dict) and "struct" in vk:
                    self.count["field"] += len(vk["struct"]["fields"])
                    fs = [f"{self.idx[str(f)]['name']}: {self.ty(self.idx[str(f)]['inner']['struct_field'])}"
                          for f in vk["struct"]["fields"]]
                    self.emit("variant", vpath, " { " + ", ".join(fs) + " }", vit)
                elif isinstance(vk, dict) and "tuple" in vk:
                    fs = ["_" if f is None else self.ty(self.idx[str(f)]["inner"]["struct_field"]) for f in vk["tuple"]]
                    self.emit("variant", vpath, "(" + ", ".join(fs) + ")", vit)
                else:
                    self.emit("variant", vpath, "", vit)
            self.impls(inner, full)
        elif k == "trait":
            self.count["trait"] += 1
            self.count["trait_item"] += len(inner["items"])
            self.emit("trait", full, self.generics(inner.get("generics")), it)
            for m in inner["items"]:
                mi = self.idx[str(m)]
                mk = kind_of(mi)
                if mk == "function":
                    pre, sig = self.signature(mi["inner"]["function"])
                    provided = " (provided)" if mi["inner"]["function"].get("has_body") else ""
                    self.emit(f"{pre}trait fn", f"{full}::{mi.get('name')}", sig + provided, mi)
                else:
                    self.emit(f"trait {mk}", f"{full}::{mi.get('name')}", "", mi)
        elif k == "function":
            self.count["function"] += 1
            pre, sig = self.signature(inner)
            self.emit(f"{pre}fn", full, sig, it)
        elif k in ("constant", "static"):
            self.count[k] += 1
            t = inner.get("type") if isinstance(inner, dict) else None
            self.emit("const" if k == "constant" else "static", full, ": " + self.ty(t) if t else "", it)
        elif k == "type_alias":
            self.count[k] += 1
            self.emit("type", full, " = " + self.ty(inner.get("type")), it)
        else:
            self.count[k] += 1
            self.emit(k, full, "", it)


def main():
    args = sys.argv[1:]
    path = next((a for a in args if a.endswith(".json")), None) or rustdoc_json()
    d = json.load(open(path))
    api = Api(d)
    api.visit(d["root"], [])  # the public path of every item
    public = api.public
    api = Api(d)
    api.public = public
    api.visit(d["root"], [])
    c = api.count
    items = sum(v for k, v in c.items() if k not in ("module", "field"))
    print(f"public API: modules {c['module']}  items {items}  pub fields {c['field']}")
    text = "\n".join(sorted(set(api.lines))) + "\n"
    if "--bless" in args:
        open(LISTING, "w").write(text)
        print(f"wrote {LISTING} ({text.count(chr(10))} lines)")
        return 0
    old = open(LISTING).read() if os.path.exists(LISTING) else ""
    if old == text:
        print(f"the public API matches {os.path.relpath(LISTING, ROOT)}")
        return 0
    import difflib
    sys.stdout.writelines(difflib.unified_diff(
        old.splitlines(True), text.splitlines(True), "public-api.txt (committed)", "public API (now)"))
    print("\nThe public API changed. If that is deliberate, run `python3 .ci/public_api.py --bless`,"
          " commit .ci/public-api.txt and note the change in CHANGELOG.md (breaking changes marked).")
    return 1


if __name__ == "__main__":
    sys.exit(main())
