#!/usr/bin/env python3
"""rk8pd_weights.py: the weights with which src/kernel/cd_engine.c takes f' at
both ends of an rk8pd step from the step's own stages (stage_rates).

Input: GSL's rk8pd tableau as bench/rk8pd_tableau.c prints it. Stage 14 is
the evaluation GSL makes at the step's end for dydt_out (its row of A is b).
A continuous extension y(t0 + th h) = y0 + h sum_i b_i(th) k_i, b_i of degree
7 in th, satisfies every order condition up to order 5, the highest these
14 stages admit (order 6 leaves a residual of 4e-3 whatever the degree):
sum_i b_i(th) Phi_i(t) = th^r(t) / gamma(t) for every rooted tree t of order
r <= 5, as polynomial identities in th; and y, y' match the step at both
ends (b(1) = b, b'(0) = e_1, b'(1) = e_14). Of the solutions, the one whose
residuals at orders 6 and 7 (weighted 1/gamma, as they enter the error) are
least. The weights printed are b_i''(0) and b_i''(1): h f'(t0) and
h f'(t0 + h) as sums of w_i k_i.

Needs mpmath (Debian python3-mpmath): a derivation kept for the record, not a
build or test dependency.
"""
import sys
from mpmath import mp, mpf, matrix, qr_solve

mp.dps = 40
S, P, SOFT, D = 14, 5, 2, 7
A = [[mpf(0)] * S for _ in range(S)]
c = [mpf(0)] * S
b = [mpf(0)] * S
for line in open(sys.argv[1] if len(sys.argv) > 1 else "tab.txt"):
    w = line.split()
    if w and w[0] == "c":
        c[int(w[1])] = mpf(w[2])
    elif w and w[0] == "a":
        A[int(w[1])][int(w[2])] = mpf(w[3])
    elif w and w[0] == "b":
        b[int(w[1])] = mpf(w[2])
for m in range(13):
    A[13][m] = b[m]
c[13] = mpf(1)

# rooted trees: a tree is the sorted tuple of its subtrees
trees = {1: [()]}


def forests(left, least):
    """Multisets of trees (in a total order, from `least` up) of total order `left`."""
    if left == 0:
        yield ()
        return
    for n in range(1, left + 1):
        for t in trees[n]:
            if least is not None and (n, t) < least:
                continue
            for rest in forests(left - n, (n, t)):
                yield ((n, t),) + rest


for n in range(2, P + SOFT + 1):
    trees[n] = [tuple(x[1] for x in f) for f in forests(n - 1, None)]


def order(t):
    return 1 + sum(order(s) for s in t)


def gamma(t):
    g = order(t)
    for s in t:
        g *= gamma(s)
    return g


memo = {}


def Phi(t):
    """The elementary weights of tree t at every stage."""
    if t not in memo:
        v = [mpf(1)] * S
        for s in t:
            ps = Phi(s)
            for i in range(S):
                v[i] *= sum(A[i][j] * ps[j] for j in range(S))
        memo[t] = v
    return memo[t]


def unit(i, j):
    return i * D + (j - 1)


rows, rhs = [], []
BIG = mpf(10) ** 15   # the hard conditions, against the soft ones
for n in range(1, P + SOFT + 1):
    for t in trees[n]:
        w = BIG if n <= P else mpf(1) / gamma(t)
        for j in range(1, D + 1):
            row = [mpf(0)] * (S * D)
            for i in range(S):
                row[unit(i, j)] = w * Phi(t)[i]
            rows.append(row)
            rhs.append(w * (mpf(1) / gamma(t) if j == n else mpf(0)))
for i in range(S):
    row = [mpf(0)] * (S * D)
    for j in range(1, D + 1):
        row[unit(i, j)] = BIG
    rows.append(row)
    rhs.append(BIG * (b[i] if i < 13 else mpf(0)))
    row = [mpf(0)] * (S * D)
    row[unit(i, 1)] = BIG
    rows.append(row)
    rhs.append(BIG if i == 0 else mpf(0))
    row = [mpf(0)] * (S * D)
    for j in range(1, D + 1):
        row[unit(i, j)] = BIG * j
    rows.append(row)
    rhs.append(BIG if i == 13 else mpf(0))
x, _ = qr_solve(matrix(rows), matrix(rhs))
beta = [[x[unit(i, j)] for j in range(1, D + 1)] for i in range(S)]
worst = 0
for n in range(1, P + 1):
    for t in trees[n]:
        for j in range(1, D + 1):
            v = sum(beta[i][j - 1] * Phi(t)[i] for i in range(S))
            worst = max(worst, abs(v - (mpf(1) / gamma(t) if j == n else 0)))
print("order conditions up to %d: largest residual %s" % (P, mp.nstr(worst, 3)))
print("stage  w0 = b''(0)               w1 = b''(1)")
for i in range(S):
    w0 = 2 * beta[i][1]
    w1 = sum((j + 1) * j * beta[i][j] for j in range(D))
    print("%5d  % .17e  % .17e" % (i + 1, float(w0), float(w1)))
