input: scan.nii.gz
surface:
  smothing: {iterations: many, relaxation: 3}
segmentation: {seeds: [[1, 2]], fill_holes: maybe, lower: 5, upper: 1}
outlets: {inlet: [1, 2, 3], growth_factor: 9}
volume: {formats: [vtu, stl]}
threads: -1
