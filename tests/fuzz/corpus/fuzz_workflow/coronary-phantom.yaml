# A coronary-like phantom: a CT-like image (background 0, lumen 400, blur and noise) of a
# slender tree with 17 tips. Make its image first (from the repository root):
#   build/arbormesh phantom -o out/examples/coronary.nii.gz --truth out/examples/coronary-truth.json \
#       --generations 4 --root-radius 1.5 --branch-angle 30 --curvature 0.2 --spacing 0.15 --seed 4
#   build/arbormesh run workflows/examples/coronary-phantom.yaml
input: ../../out/examples/coronary.nii.gz
output_dir: ../../out/examples/coronary
segmentation: {lower: 200, largest_component: true, fill_holes: true}
surface: {smoothing: {method: volume_conserving, iterations: 20, relaxation: 0.5}}
outlets: {}
volume: {edge_length: 0.25, formats: [vtu, msh, simvascular]}
