# Published criteria and values for rodent hippocampal place cells, each with its source and
# where its text was checked (2026-12-13, from the stored public pages named under
# `checked_at`). Only what could be read is given a value; a statistic whose published
# range could not be checked from here says so instead of quoting a number from memory.
# Read by vpce.analysis.place_cell_classification (the criteria's sources) and by the
# `analysis_tables` rule (tables/place_cells_vs_ca1.csv).

criteria:
  information_significant:
    rule: spatial information above the 95th percentile of the cell's own shift-shuffle null (p < 0.05)
    source: >-
      Zhang W, Donoghue T, Qasim SE, Jacobs J (2026) Evaluating place cell detection methods in
      rats and humans. PLOS Comput Biol 22(5). doi:10.1371/journal.pcbi.1013488 (SI permutation
      test, p < 0.05). Stricter: Markus EJ et al. (1994) Hippocampus 4(4):410-421, z >= 2.29 over
      100 time shifts (one-tailed p = 0.01).
    checked_at: https://journals.plos.org/ploscompbiol/article/figures?id=10.1371%2Fjournal.pcbi.1013488
  information_above_minimum:
    rule: spatial information >= analysis.place_cell_criteria.min_information_bits
    source: >-
      Zhang et al. (2026), as above: "SI thresholding (SI > 0.25)". Skaggs information is
      invariant to the rate's scale, so bits per unit activation compare with bits per spike.
    checked_at: https://journals.plos.org/ploscompbiol/article/figures?id=10.1371%2Fjournal.pcbi.1013488
  compact_field:
    rule: >-
      at least one field (analysis.field_threshold_fraction of the peak, field_min_bins bins)
      and the largest covers at most analysis.place_cell_criteria.max_field_fraction of the
      visited area
    source: >-
      Our bound: no published share of the arena could be checked from here. It is lenient:
      dorsal fields are under about 50 cm across (Hasselmo 2008, below), about 0.2 m2, where the
      open arena's visited area (the bins the walk took an image in) is about 12 m2. The 20 %-of-peak field rule is FMAToolbox's
      default (FiringCurve, threshold 0.2).
    checked_at: https://fmatoolbox.sourceforge.net/Contents/FMAToolbox/Analyses/FiringCurve.html
  stable:
    rule: >-
      Pearson r between the rate maps of the first and second half of the walk >=
      analysis.place_cell_criteria.min_stability
    source: >-
      Stability over repeated traversals is one of the four published detection methods compared
      by Grijseels DM, Shaw K, Barry C, Hall CN (2021) Choice of method of place cell
      classification determines the population of cells identified. PLOS Comput Biol (2021),
      doi:10.1371/journal.pcbi.1008835. The 0.5 is our choice: no published value was checked.
    checked_at: https://dx.plos.org/10.1371/journal.pcbi.1008835

# One row of tables/place_cells_vs_ca1.csv per fact and model: `vpce` names the column of
# tables/place_cells.csv (dense cells) shown beside it; `at_most` / `at_least`, where the
# published statement gives a bound, is checked against it (else within_ca1 is empty).
facts:
  - statistic: spatial information (bits)
    vpce: median_spatial_information
    at_least: 0.25
    published: place cells are classified at SI > 0.25 bits/spike with a permutation test (rat CA1, linear track)
    source: Zhang et al. (2026) PLOS Comput Biol 22(5), doi:10.1371/journal.pcbi.1013488
    checked_at: https://journals.plos.org/ploscompbiol/article/figures?id=10.1371%2Fjournal.pcbi.1013488
  - statistic: largest field area (m2)
    vpce: median_largest_field_area_m2
    at_most: 0.196
    published: "most cells show relatively small firing fields (<50 cm diameter) in dorsal hippocampus (0.196 m2 is a 50 cm disc)"
    source: Hasselmo ME (2008) Science 321:46-47 (perspective), doi:10.1126/science.1160121
    checked_at: https://pmc.ncbi.nlm.nih.gov/articles/PMC2590634
  - statistic: share of cells with more than one field
    vpce: fraction_multi_field
    published: >-
      most place cells have a single field in a standard 76 cm cylinder; CA1, CA3 and DG cells
      have multiple, irregularly spaced fields in a larger 1.8 x 1.4 m box (the open arena here
      is larger still)
    source: Park E, Dvorak D, Fenton AA (2011) PLoS One, doi:10.1371/journal.pone.0022349
    checked_at: https://www.eneuro.org/lookup/external-ref?access_num=10.1371/journal.pone.0022349&link_type=DOI
  - statistic: share of cells with a place field
    vpce: fraction_with_field
    published: a subset of hippocampal pyramidal neurons are place cells, the remaining neurons essentially silent
    source: Epsztein J, Brecht M, Lee AK (2011) Neuron 70(1):109-120, doi:10.1016/j.neuron.2011.03.006
    checked_at: https://pmc.ncbi.nlm.nih.gov/articles/PMC3221010
  - statistic: sparsity (Skaggs)
    vpce: median_sparsity
    published: not checked from here (Skaggs et al. 1996 define it; no published CA1 range could be read)
    source: ""
    checked_at: ""
