"""The runner's pipeline, one module per stage (pengu_sim.runner._run_chunk strings them together):

1. build (``build``): the batch, its controllers and sensor models, reset to the neutral pose;
2. settle and fork (``settle``): the shared part of the trial simulated once and forked;
3. tick (``tick``): the controllers on the readings, then the physics, one control tick;
4. measure (``measure``): contacts, velocities and traces, reduced to the measured columns;
5. decide (``decide``): how and when each rollout ended, and its success — by the rules of
   ``criteria``, the one place a success criterion is evaluated (docs/DESIGN.md §3.4);
6. assemble columns (``assemble``): chunks joined, inputs added, the registry's order.
"""
