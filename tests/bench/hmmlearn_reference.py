"""hmmlearn reference for tests/bench/models.bench.ts: Baum-Welch on the same constrained LHMM.

Reads a JSON job {means, sds, startprob, transmat (dense N x N, zeros outside the loop topology),
sequences: [[...], ...], nIter} from argv[1] and prints {history, finalLogLik, transmat, seconds}.
Fixed Gaussian emissions and start distribution (params='t', init_params=''): only the transitions
are re-estimated; the sparse initial transmat keeps the topology zeros at zero.
"""
import json
import sys
import time

import numpy as np
from hmmlearn import hmm

job = json.load(open(sys.argv[1]))
n = len(job["means"])
seqs = [np.asarray(s, dtype=float).reshape(-1, 1) for s in job["sequences"]]
X = np.concatenate(seqs)
lengths = [len(s) for s in seqs]
implementation = job.get("implementation", "log")
model = hmm.GaussianHMM(
    n_components=n,
    covariance_type="diag",
    params="t",
    init_params="",
    n_iter=int(job["nIter"]),
    tol=-np.inf,
    implementation=implementation,
)
model.startprob_ = np.asarray(job["startprob"], dtype=float)
model.transmat_ = np.asarray(job["transmat"], dtype=float)
model.means_ = np.asarray(job["means"], dtype=float).reshape(n, 1)
model.covars_ = (np.asarray(job["sds"], dtype=float) ** 2).reshape(n, 1)
t0 = time.perf_counter()
model.fit(X, lengths)
seconds = time.perf_counter() - t0
final = model.score(X, lengths)
print(
    json.dumps(
        {
            "history": [float(v) for v in model.monitor_.history],
            "finalLogLik": float(final),
            "transmat": model.transmat_.tolist(),
            "seconds": seconds,
            "implementation": implementation,
        }
    )
)
