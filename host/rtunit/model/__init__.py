"""Models of the device: what it computes and what it holds, bit for bit.

- rtunit.model.softfloat: the float units (rtl/fp/fp_*.v)
- rtunit.model.golden: traversal and intersection exactly as the RTL runs them
- rtunit.model.bvh: the BVH builder and the packer into the scene-memory layout
- rtunit.model.quant: quantized (q16) boxes
"""
