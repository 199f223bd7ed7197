//! Point clouds: PCD and PLY readers for labelled (segmented) clouds.
