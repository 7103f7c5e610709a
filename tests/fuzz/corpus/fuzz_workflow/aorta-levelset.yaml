# The real abdominal aorta of the vmtk test data (../shared/data/vmtk-aorta): its level set
# (vessel where the value is < 0) through every stage → one inlet and two outlets.
# From the repository root: build/arbormesh run workflows/examples/aorta-levelset.yaml
input: ../../../shared/data/vmtk-aorta/aorta-final-levelset.mha
output_dir: ../../out/aorta-levelset
segmentation: {upper: -1.0e-6}
surface: {smoothing: {method: volume_conserving, iterations: 20}}
outlets: {}
volume: {edge_length: 1.0}
