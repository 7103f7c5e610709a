# Starting from a surface you already have (STL, VTP, VTK, OBJ, PLY): segmentation and
# extraction are skipped. Here the closed marching-cubes surface of the vmtk aorta.
#   build/arbormesh run workflows/examples/from-surface.yaml
surface: {input: ../../../shared/data/vmtk-aorta/aorta-surface.vtp}
output_dir: ../../out/from-surface
outlets: {}
volume: {edge_length: 1.0, formats: [vtu, msh, simvascular]}
