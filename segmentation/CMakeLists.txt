# filled by the segmentation module
