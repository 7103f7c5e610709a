defaults: &d {iterations: 5}
input: a.nii
surface: {smoothing: *d}
--- 
second: doc
