"""What a Dask worker imports before its first job: ``dask worker … --preload onedemo.app.campaign.worker``.

A campaign's jobs need onedemo's learning, planning, code generation and physics (MuJoCo, the planners, the
program interpreter). A process-pool worker forked from the campaign's process has most of them already; a Dask
worker is a fresh interpreter and would import them while it runs its first job, one or two seconds of every
worker's time inside the first stage. Listed as a preload (``--scheduler local:N`` sets it for its own workers;
``docs/cluster.md`` gives the flag for workers started by hand), they are imported while the worker starts,
before the study's clock runs. Importing this module has no other effect.
"""

from __future__ import annotations

import onedemo.app.campaign.demonstration
import onedemo.app.campaign.faults
import onedemo.app.campaign.jobs
import onedemo.app.campaign.stages
import onedemo.app.recovery
import onedemo.app.simulate
import onedemo.robot.executor
import onedemo.sim.cell
import onedemo.sim.demonstrator

MODULES = (
    onedemo.app.campaign.demonstration,
    onedemo.app.campaign.faults,
    onedemo.app.campaign.jobs,
    onedemo.app.campaign.stages,
    onedemo.app.recovery,
    onedemo.app.simulate,
    onedemo.robot.executor,
    onedemo.sim.cell,
    onedemo.sim.demonstrator,
)
"""The modules a worker runs jobs from, imported here (kept, so that no import is unused)."""
