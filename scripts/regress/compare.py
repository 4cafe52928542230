#!/usr/bin/env python3
"""Compares two output trees of scripts/regress/run.sh: every number of every JSON, CSV (results, not
completion-ordered rows.csv) and text file, to 1e-12 relative; timings, commands and paths ignored.
Usage: compare.py DIR_A DIR_B [BINARY_NAME_A BINARY_NAME_B]"""
import json, csv, sys, os, math, glob
A, B = sys.argv[1], sys.argv[2]
IGN = {'wall_s','wall_s_this_run','search_s','command','elapsed_s','plan_path'}
bad = []
def num(x):
    try: return float(x)
    except: return None
def cmpv(a, b, path):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in set(a)|set(b):
            if k in IGN: continue
            if k not in a or k not in b: bad.append(f"{path}.{k}: key only in one"); continue
            cmpv(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a)!=len(b): bad.append(f"{path}: len {len(a)} vs {len(b)}"); return
        for i,(x,y) in enumerate(zip(a,b)): cmpv(x,y,f"{path}[{i}]")
    elif isinstance(a,(int,float)) and isinstance(b,(int,float)) and not isinstance(a,bool):
        if not close(a,b): bad.append(f"{path}: {a} vs {b}")
    elif isinstance(a,str) and isinstance(b,str):
        if a!=b:
            x,y=num(a),num(b)
            if x is None or y is None or not close(x,y):
                if A in a and B in b: return
                bad.append(f"{path}: {a!r} vs {b!r}")
    elif a!=b: bad.append(f"{path}: {a!r} vs {b!r}")
def close(a,b):
    if a==b: return True
    if isinstance(a,float) and isinstance(b,float) and math.isnan(a) and math.isnan(b): return True
    return abs(a-b) <= 1e-12*max(abs(a),abs(b))
def cmpcsv(pa,pb):
    ra=list(csv.reader(open(pa))); rb=list(csv.reader(open(pb)))
    if len(ra)!=len(rb): bad.append(f"{pa}: rows {len(ra)} vs {len(rb)}"); return
    h=ra[0]
    if ra[0]!=rb[0]: bad.append(f"{pa}: header differs {ra[0]} vs {rb[0]}")
    for i,(x,y) in enumerate(zip(ra,rb)):
        for j,(u,v) in enumerate(zip(x,y)):
            col=h[j] if j<len(h) else j
            if col in IGN: continue
            if u!=v:
                p,q=num(u),num(v)
                if p is None or q is None or not close(p,q):
                    bad.append(f"{pa}:{i}:{col}: {u} vs {v}")
n=0
for root,_,files in os.walk(A):
    for f in files:
        pa=os.path.join(root,f); pb=pa.replace(A,B,1)
        if not os.path.exists(pb): bad.append(f"missing {pb}"); continue
        n+=1
        if f.endswith('.json') or f.endswith('.err') and False:
            try: ja=json.load(open(pa)); jb=json.load(open(pb))
            except Exception as e:
                if open(pa).read()!=open(pb).read(): bad.append(f"{pa}: not json and differs")
                continue
            cmpv(ja,jb,pa)
        elif f == 'rows.csv': continue
        elif f.endswith('.csv'): cmpcsv(pa,pb)
        elif f.endswith(('.md','.toml','.svg','.dxf','.vtp','.pvd','.vtk','.log')):
            import re
            norm=lambda t: '\n'.join(l for l in t.splitlines() if 's of search' not in l and 'Produced by magswim' not in l and '"command"' not in l)
            a=norm(open(pa,errors='replace').read().replace(A,'X').replace(sys.argv[3] if len(sys.argv)>3 else 'magswim','M')); b=norm(open(pb,errors='replace').read().replace(B,'X').replace(sys.argv[4] if len(sys.argv)>4 else 'magswim','M'))
            if a!=b:
                la=a.splitlines(); lb=b.splitlines()
                d=[(i,x,y) for i,(x,y) in enumerate(zip(la,lb)) if x!=y]
                bad.append(f"{pa}: text differs in {len(d)} lines (of {len(la)}/{len(lb)}); first: {d[:2]}")
print(f"{n} files compared; {len(bad)} differences")
for b in bad[:60]: print(" ", b)
