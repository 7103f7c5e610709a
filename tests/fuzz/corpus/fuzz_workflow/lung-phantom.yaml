# A lung-like phantom: an asymmetric airway tree with many tips. Make its image first:
#   build/arbormesh phantom -o out/examples/lung.nii.gz --truth out/examples/lung-truth.json \
#       --generations 7 --root-radius 3 --asymmetry 0.3 --min-radius 0.6 --spacing 0.2 --seed 2
#   build/arbormesh run workflows/examples/lung-phantom.yaml
input: ../../out/examples/lung.nii.gz
output_dir: ../../out/examples/lung
segmentation: {lower: 200}
surface: {smoothing: {iterations: 20}}
outlets: {}
volume: {edge_length: 0.4, formats: [vtu, msh]}
