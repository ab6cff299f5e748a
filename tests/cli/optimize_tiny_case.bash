# The tiny drilling design study of the optimize CLI tests (sourced; needs $OUT): a Ø30 mm auger
# in a Ø60 mm bin of 3 mm spheres drilled 18 mm deep, full model per point (no reduced
# evaluation), only the speed free, 3 initial points and a budget of 4.
SETS=(--set auger.outer_diameter_m=0.03 --set auger.shaft_diameter_m=0.01 --set auger.pitch_m=0.02
      --set auger.turns=1.5 --set auger.tip_length_m=0.01 --set auger.max_edge_m=0.004
      --set auger.blade_thickness_m=0.002 --set auger.shaft_extension_m=0.02 --set drill.bin_diameter_m=0.06
      --set drill.bin_height_m=0.06 --set soil.radius_m=0.003 --set 'soil.clump_weights=[1.0,0.0,0.0,0.0]'
      --set soil.bed_depth_m=0.03 --set drill.depth_m=0.018 --set drill.settle_s=0.25
      --set "drill.bed_cache_dir=\"$OUT/cache\"" --set fem.cells_per_turn=16 --set fem.cells_radial=2
      --set 'optimize.evaluation.set=[]' --set optimize.budget=4 --set optimize.initial_points=3
      --set optimize.hole_diameter_m=0.028 --set optimize.max_time_per_hole_s=1.0
      --set optimize.outer_diameter_m.lower=0.028 --set optimize.outer_diameter_m.upper=0.032
      --set optimize.outer_diameter_m.value=0.03 --set optimize.outer_diameter_m.fixed=true
      --set optimize.pitch_m.lower=0.018 --set optimize.pitch_m.upper=0.022 --set optimize.pitch_m.value=0.02
      --set optimize.pitch_m.fixed=true --set optimize.blade_thickness_m.value=0.002
      --set optimize.blade_thickness_m.fixed=true --set optimize.feed_m_s.value=0.07 --set optimize.feed_m_s.fixed=true)
