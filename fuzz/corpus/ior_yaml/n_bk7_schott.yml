# Reconstructed in refractiveindex.info format for vitrail from two tables in
# ../shared/data/materials/glass (sellmeier_coefficients.csv row schott_n_bk7 and n_bk7_schott_k.csv),
# both copied unchanged (apart from um -> nm) from the refractiveindex.info database
# (CC0 1.0) file database/data/specs/schott/optical/N-BK7.yml at commit
# ff11b5897ef0754b15d939d921eb6c745693cbd1. Wavelengths here are in micrometres again.

REFERENCES: |
    SCHOTT Zemax catalogue 2017-01-20b (obtained from http://www.schott.com)
COMMENTS: |
    N-BK7 (SCHOTT), 20 degC; n from the Sellmeier formula, k from SCHOTT internal transmittance data
DATA:
  - type: formula 2
    wavelength_range: 0.3 2.5
    coefficients: 0 1.03961212 0.00600069867 0.231792344 0.0200179144 1.01046945 103.560653
  - type: tabulated k
    data: |
        0.3 0.0000028607
        0.31 0.0000013679
        0.32 0.00000066608
        0.334 0.00000026415
        0.35 0.000000092894
        0.365 0.000000034191
        0.37 0.000000027405
        0.38 0.00000002074
        0.39 0.000000013731
        0.4 0.000000010227
        0.405 0.0000000090558
        0.42 0.0000000093912
        0.436 0.000000011147
        0.46 0.000000010286
        0.5 0.0000000095781
        0.546 0.0000000069658
        0.58 0.0000000092541
        0.62 0.000000011877
        0.66 0.000000012643
        0.7 0.0000000089305
        1.06 0.000000010137
        1.53 0.00000009839
        1.97 0.0000010933
        2.325 0.0000042911
        2.5 0.00000813
