#!/usr/bin/env python3
"""Cut a loop out of compiler assembly (AT&T, `rustc --emit asm`) as straight-line code for llvm-mca.

    seq.py FILE.s A-B[xN] ...

concatenates the 1-based inclusive line ranges A-B of FILE.s, each repeated N times (default 1),
drops labels and directives, points every direct branch at one label and drops indirect ones.
The ranges depend on the build: find the loop labels (`.LBB...`) and their back edges in the
function, then give the loop head, each loop body times its trip count, and the glue between
them in order (docs/performance.md, "What bounds the AVX2 kernel (session 10)").
"""
import sys,re
# seq.py FILE.s a-b[xN] ...: concatenates line ranges (1-based, inclusive), each repeated N times,
# with branches retargeted to one label and assembler directives dropped (straight-line for llvm-mca)
lines=open(sys.argv[1]).read().split('\n')
out=['L0:']
for spec in sys.argv[2:]:
    r,_,n=spec.partition('x'); a,b=map(int,r.split('-')); n=int(n or 1)
    body=[]
    for l in lines[a-1:b]:
        s=l.strip()
        if not s or s.startswith(('.','#')) or s.endswith(':'): continue
        if re.match(r'j[a-z]+\s',s):
            if '*' in s: continue
            s=s.split()[0]+'\tL0'
        body.append('\t'+s)
    out+=body*n
print('\n'.join(out))
