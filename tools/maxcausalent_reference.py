#!/usr/bin/env python3
"""An independent maximum causal entropy IRL (Ziebart 2010), discounted and infinite-horizon,
with terminal states: numpy only, written from the equations, as a reference for `irl learn`.

    /usr/bin/python3 tools/maxcausalent_reference.py MDP.json DEMOS.csv > ref.json
    irl evaluate --mdp MDP.json --true-weights TRUE.json --learned-weights ref.json
    /usr/bin/python3 tools/maxcausalent_reference.py MDP.json DEMOS.csv --gradient-at W.json

Fits the weights by Adam on the log-likelihood gradient (empirical minus expected discounted
feature counts from the demonstrations' first states) for 3000 steps; complete data only. With
--gradient-at it prints that gradient at the weights of W.json instead (0 at any optimum).
"""
import json, csv, sys, numpy as np
m = json.load(open(sys.argv[1])); S, A, F, g = m['states'], m['actions'], m['features'], m['discount']
T = np.zeros((S, A, S)); phi = np.zeros((S, A, F)); term = set(m.get('terminal', []))
for s, a, n, p in m['transitions']: T[s, a, n] += p
for s, a, f, v in m['feature_map']: phi[s, a, f] = v
ok = T.sum(2) > 0
for s in term: ok[s, :] = True
steps = {}
for r in csv.DictReader(open(sys.argv[2])): steps.setdefault(r['traj'], []).append((int(r['state']), int(r['action'])))
emp = np.zeros(F); start = np.zeros(S)
for tr in steps.values():
    start[tr[0][0]] += 1 / len(steps)
    for t, (s, a) in enumerate(tr): emp += g ** t * phi[s, a] / len(steps)
def policy(th):
    R = phi @ th; V = np.zeros(S)
    for _ in range(2000):
        Q = np.where(ok, R + g * T @ V, -np.inf); Vn = np.logaddexp.reduce(Q, axis=1)
        if np.max(abs(Vn - V)) < 1e-12: V = Vn; break
        V = Vn
    return np.exp(Q - V[:, None])
def expected(pi):
    d = np.zeros(S); mu = start.copy()
    for _ in range(3000):
        d += mu; mu = g * np.einsum('s,sa,san->n', mu, pi, T)
        if mu.sum() < 1e-13: break
    return np.einsum('s,sa,saf->f', d, pi, phi)
if len(sys.argv) > 4 and sys.argv[3] == '--gradient-at':
    th = np.array(json.load(open(sys.argv[4]))['weights'])
    print(json.dumps({"gradient": (emp - expected(policy(th))).tolist()}))
    sys.exit(0)
th = np.zeros(F); mom = np.zeros(F); sq = np.zeros(F)
for it in range(1, 3001):
    grad = emp - expected(policy(th))  # gradient of the log-likelihood
    mom = 0.9 * mom + 0.1 * grad; sq = 0.999 * sq + 0.001 * grad ** 2
    th += 0.05 * (mom / (1 - 0.9 ** it)) / (np.sqrt(sq / (1 - 0.999 ** it)) + 1e-8)
print(json.dumps({"weights": th.tolist(), "gradient_norm": float(np.max(abs(grad)))}))
