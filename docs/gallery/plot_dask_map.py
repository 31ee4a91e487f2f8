"""
A stability map on a Dask cluster
=================================

*A designer's question:* a fine map over two parameters takes long on one machine; can it be
spread over a cluster, and is the result still exactly the local one?

``abbsim.dask.stability_map`` fills the map in tiles, one task each, on any
``distributed.Client`` (here a small in-process cluster; on a batch cluster the same call runs
on every node) and assembles the same ``StabilityMap`` as ``abbsim.stability_map``, bit for
bit. The whole request is checked on the client before any task is submitted. The map is
figure 4b of the paper: the spin speed against the translational damping zeta_t.
"""

import numpy as np
from distributed import Client, LocalCluster

import abbsim
import abbsim.dask

p = abbsim.Params.paper()
x = ("omega_ratio", np.linspace(0.05, 5.0, 100))
y = ("zeta_t", np.linspace(0.0, 0.05, 60))
with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
    with Client(cluster) as client:
        m = abbsim.dask.stability_map(p, x=x, y=y, chunks=(20, 25), client=client)
local = abbsim.stability_map(p, x=x, y=y)
print(m)
print("equal to the local map:", m == local)
ax = m.plot()
ax.set_title("stability over omega/omega0 and zeta_t (12 tiles on a Dask cluster)")
ax.figure.tight_layout()
