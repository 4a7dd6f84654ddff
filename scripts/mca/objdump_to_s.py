#!/usr/bin/env python3
"""Turn `objdump -d --no-show-raw-insn` lines of one loop into an llvm-mca input.

    objdump_to_s.py LOOP.dis > LOOP.s

Branch targets become one label; indirect jumps, padding and comments are dropped.
"""
import sys, re
out=[".intel_syntax noprefix" if False else "", "L0:"]
for l in open(sys.argv[1]):
    m=re.match(r'\s+[0-9a-f]+:\t(.*)',l)
    if not m: continue
    ins=m.group(1).split('#')[0].strip()
    ins=re.sub(r'<[^>]*>','',ins).strip()
    if ins.startswith('cs ') or ins.startswith('nop'): continue
    op=ins.split()[0]
    if op.startswith('j'):
        if '*' in ins: continue
        ins=op+' L0'
    out.append('  '+ins)
print('\n'.join(out))
