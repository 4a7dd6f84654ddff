#!/usr/bin/env python3
"""Count the instructions of a straight-line .s file (from seq.py or objdump_to_s.py) by class.

    classes.py FILE.s [POINTS]

prints each class's count and count / POINTS (default 32: one chunk of eight 4-lane registers).
"all vector loads" counts plain vector loads and arithmetic with a folded memory operand
(broadcasts from memory are counted apart).
"""
import sys,re,collections
pts=float(sys.argv[2]) if len(sys.argv)>2 else 32
c=collections.Counter()
for l in open(sys.argv[1]):
    s=l.strip()
    if not s or s.endswith(':'): continue
    op=s.split()[0]; args=s[len(op):].strip()
    parts=re.split(r',\s*(?![^(]*\))',args) if args else []
    mem=[i for i,p in enumerate(parts) if '(' in p]
    if op.startswith(('vfmadd','vfmsub','vfnmadd','vfnmsub')): k='FMA'
    elif op=='vmulpd': k='mul'
    elif op in('vaddpd','vsubpd'): k='add/sub'
    elif op in('vdivpd','vsqrtpd'): k='div/sqrt'
    elif op.startswith('vcmp') or op.startswith('vpcmpgt'): k='compare'
    elif op in('vandpd','vpand','vandnpd','vpandn','vorpd','vpor','vxorpd','vpxor','vblendvpd','vpblendvb','vblendpd'): k='logic/blend/sign/zero'
    elif op.startswith(('vperm','vshuf','vunpck','vextract','vinsert','vbroadcast','vpbroadcast','vmovddup')): k='broadcast/shuffle'
    elif op.startswith('vmov'):
        k='vector store' if mem and mem[-1]==len(parts)-1 else ('vector load' if mem else 'reg-reg move')
    elif op.startswith('j'): k='branch'
    else: k='integer/other'
    c[k]+=1
    if k not in('vector store','vector load') and op.startswith('v') and mem and mem[0]!=len(parts)-1: c['  (of which with a folded load)']+=1
    if k in ('vector load',) or (op.startswith('v') and mem and mem[-1]!=len(parts)-1): c['= all vector loads']+=1
tot=sum(v for k,v in c.items() if not k.startswith((' ','=')))
for k,v in sorted(c.items(), key=lambda x:-x[1]):
    print(f"{k:34s} {v:6d} {v/pts:7.2f}")
print(f"{'total':34s} {tot:6d} {tot/pts:7.2f}")
