#!/usr/bin/env python3
"""Discrete stability of the paper arm's joint servos (planar; links 6/6/3 m, 1 kg, 0.2 m wide).

Usage: tools/servo_stability.py KP0,KP1,KP2 KD0,KD1,KD2 [DT]
Prints dt * max eig(M^-1 Kd) (the explicit damping loop needs < 2; keep it below 1) and the
fastest/slowest closed-loop frequencies sqrt(eig(M^-1 Kp)) in rad/s at a few postures.
Plain Python: M(q) from the centre-of-mass Jacobians, eigenvalues by power iteration.
"""
import math
L=[6,6,3]; m=[1,1,1]; w=0.2
I=[mm*(w*w+l*l)/12 for mm,l in zip(m,L)]
def M(q):
    n=3; Mm=[[0.0]*n for _ in range(n)]
    phi=[sum(q[:i+1]) for i in range(n)]
    for i in range(n):
        J=[[0.0]*n for _ in range(2)]
        for j in range(i+1):
            px=pz=0.0
            for k in range(j,i):
                px+=L[k]*math.sin(phi[k]); pz+=L[k]*math.cos(phi[k])
            px+=L[i]/2*math.sin(phi[i]); pz+=L[i]/2*math.cos(phi[i])
            J[0][j]=pz; J[1][j]=-px
        for a in range(n):
            for b in range(n):
                Mm[a][b]+=m[i]*(J[0][a]*J[0][b]+J[1][a]*J[1][b])+(I[i] if (a<=i and b<=i) else 0)
    return Mm
def inv3(A):
    a,b,c=A[0];d,e,f=A[1];g,h,i=A[2]
    det=a*(e*i-f*h)-b*(d*i-f*g)+c*(d*h-e*g)
    return [[(e*i-f*h)/det,(c*h-b*i)/det,(b*f-c*e)/det],[(f*g-d*i)/det,(a*i-c*g)/det,(c*d-a*f)/det],[(d*h-e*g)/det,(b*g-a*h)/det,(a*e-b*d)/det]]
def maxeig(A):
    v=[1.0,1.0,1.0]
    lam=0
    for _ in range(500):
        u=[sum(A[r][c]*v[c] for c in range(3)) for r in range(3)]
        lam=max(abs(x) for x in u); v=[x/lam for x in u]
    return lam
def mineig(A):
    return 1/maxeig(inv3(A))
import sys
if len(sys.argv) < 3 or sys.argv[1] in ('-h', '--help'):
    print(__doc__)
    sys.exit(0 if len(sys.argv) > 1 else 2)
kp=[float(x) for x in sys.argv[1].split(',')]; kd=[float(x) for x in sys.argv[2].split(',')]
dt=float(sys.argv[3]) if len(sys.argv) > 3 else 1/240
for q in ([0,0,0],[0.5,0.5,0.5],[1,-1,1],[1.5,1.5,1.5],[0,1.5,-1.5]):
    Mi=inv3(M(q))
    A=[[Mi[r][c]*kd[c] for c in range(3)] for r in range(3)]
    B=[[Mi[r][c]*kp[c] for c in range(3)] for r in range(3)]
    print(q, "dt*maxeig(M^-1Kd)=%.3f"%(dt*maxeig(A)), "omega max/min %.1f %.1f"%(math.sqrt(maxeig(B)), math.sqrt(mineig(B))))
print("diag Minv at 0", [round(inv3(M([0,0,0]))[i][i],3) for i in range(3)])
