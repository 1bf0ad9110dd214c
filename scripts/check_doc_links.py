#!/usr/bin/env python3
"""Check that every relative link in README.md, docs/*.md and docs/*/*.md points to an existing file (and, for .md targets, an existing heading anchor, GitHub style). Exit 1 on any broken link."""
import re, os, glob, sys
root=os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
files=['README.md']+sorted(glob.glob('docs/*.md',root_dir=root))+sorted(glob.glob('docs/*/*.md',root_dir=root))
def slug(h):
    h=h.strip().lower()
    h=re.sub(r'[^\w\- ]','',h)  # GitHub: drop punctuation except - and _
    return h.replace(' ','-')
anchors={}
for f in files:
    s=set(); seen={}
    inc=False
    for line in open(os.path.join(root,f)):
        if line.startswith('```'): inc=not inc
        if inc: continue
        m=re.match(r'^#{1,6} (.*)',line)
        if m:
            a=slug(m.group(1)); n=seen.get(a,0); seen[a]=n+1
            s.add(a if n==0 else f'{a}-{n}')
    anchors[f]=s
bad=0; n=0
for f in files:
    txt=open(os.path.join(root,f)).read()
    txt=re.sub(r'```.*?```','',txt,flags=re.S)
    for m in re.finditer(r'\]\(([^)\s]+)\)',txt):
        tgt=m.group(1)
        if re.match(r'[a-z]+:',tgt): continue
        n+=1
        path,_,anc=tgt.partition('#')
        if path:
            full=os.path.normpath(os.path.join(root,os.path.dirname(f),path))
            rel=os.path.relpath(full,root)
        else:
            full=os.path.join(root,f); rel=f
        if not os.path.exists(full):
            print(f'{f}: missing file {tgt}'); bad+=1; continue
        if anc and rel.endswith('.md') and anc not in anchors.get(rel,set()):
            print(f'{f}: missing anchor {tgt}'); bad+=1
print(f'{n} relative links checked in {len(files)} files, {bad} broken')
sys.exit(1 if bad else 0)
