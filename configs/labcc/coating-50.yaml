# Source: docs/cases.md, LAB CC coating runs, uncoated mixtures for the coating experiments
# (LAB CC, section 4), row "50 %": 90 g small (VMD 1768 um) + 90 g large (VMD 2694 um).
extends: base.yaml
run:
  name: labcc-coating-50
  description: "LAB CC coating, 50 % large: 90 g of 1768 um + 90 g of 2694 um"
dem:
  insertion:
    size:
      mixture: {diameters: "1768e-6, 2694e-6", mass_fractions: "0.5, 0.5"}
