# No probe: the run is its method (conf/method/) as it stands. The other options of this group
# are research probes, not methods: each replaces one thing in the map or navigate stage to
# ask a question of the method (docs/findings.md), and a report labels such a run
# "<method>+<probe>". Each field is a field of cogmap.method.Diagnostic (its comment says what).
defaults:
  - /schema@_here_: cogmap.method.Diagnostic
  - _self_
name: none
