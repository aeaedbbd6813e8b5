# The simulated room of Sections 3.2, 4.1 and Figure 2; cogmap.sim.Room's defaults are these values.
_target_: cogmap.sim.Room
