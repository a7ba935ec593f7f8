# A 3d bin (docs/bin.md): 24 x 24 across, 36 high, filled to 30, a square
# outlet of 8 off the middle, against the wall at x = 0; meshed as the half
# mirrored across the depth. pysilo run examples/bin.yaml --case runs/bin
silo:   {geometry: 3d, width: 24, depth: 24, height: 36, fill_height: 30, orifice: 8, outlet_x: 4}
insert: {shape: none}
mesh:   {cells_across: 24, orifice_refinement: 0}
run:    {end_time: 15}
