# The paper's published numbers (Hamilton & Weitzenfeld, Visual Place Cell Encoding), as data: the report's
# "paper vs this run" tables and claim checks read this file; no number lives in code.
# Methods: MM = multimodal, CNN = cnn (the paper's ResNet50).
source: "Hamilton & Weitzenfeld, Visual Place Cell Encoding (Neural Networks preprint)"

table1:  # Clustering quality on the 80 % formation split (paper Table 1)
  - {k: 10,  method: multimodal, silhouette: 0.130, davies_bouldin: 2.172, calinski_harabasz: 581.15}
  - {k: 20,  method: multimodal, silhouette: 0.107, davies_bouldin: 2.494, calinski_harabasz: 347.89}
  - {k: 100, method: multimodal, silhouette: 0.095, davies_bouldin: 2.340, calinski_harabasz: 108.21}
  - {k: 500, method: multimodal, silhouette: 0.185, davies_bouldin: 1.564, calinski_harabasz: 44.34}
  - {k: 10,  method: cnn, silhouette: 0.018, davies_bouldin: 4.808, calinski_harabasz: 89.21}
  - {k: 20,  method: cnn, silhouette: 0.010, davies_bouldin: 4.470, calinski_harabasz: 55.30}
  - {k: 100, method: cnn, silhouette: 0.026, davies_bouldin: 3.529, calinski_harabasz: 19.27}
  - {k: 500, method: cnn, silhouette: 0.093, davies_bouldin: 2.216, calinski_harabasz: 2.22}

table2:  # Mean similarity of activation patterns by grouping (paper Table 2)
  - {k: 10, grouping: Close-Same,        cnn: {cosine: 0.9426, pearson: 0.8236, euclidean: 0.5522}, multimodal: {cosine: 0.9074, pearson: 0.6845, euclidean: 0.6888}}
  - {k: 10, grouping: Close-Different,   cnn: {cosine: 0.7902, pearson: 0.3616, euclidean: 1.0326}, multimodal: {cosine: 0.8013, pearson: 0.3199, euclidean: 1.0382}}
  - {k: 10, grouping: Distant-Same,      cnn: {cosine: 0.7692, pearson: 0.2875, euclidean: 1.1225}, multimodal: {cosine: 0.7583, pearson: 0.2072, euclidean: 1.1782}}
  - {k: 10, grouping: Distant-Different, cnn: {cosine: 0.7736, pearson: 0.3719, euclidean: 1.0598}, multimodal: {cosine: 0.7712, pearson: 0.1874, euclidean: 1.2145}}
  - {k: 20, grouping: Close-Same,        cnn: {cosine: 0.9669, pearson: 0.8844, euclidean: 0.5973}, multimodal: {cosine: 0.9612, pearson: 0.7519, euclidean: 0.6921}}
  - {k: 20, grouping: Close-Different,   cnn: {cosine: 0.9027, pearson: 0.6299, euclidean: 1.0616}, multimodal: {cosine: 0.8810, pearson: 0.4091, euclidean: 1.2210}}
  - {k: 20, grouping: Distant-Same,      cnn: {cosine: 0.8682, pearson: 0.5004, euclidean: 1.2588}, multimodal: {cosine: 0.8694, pearson: 0.3215, euclidean: 1.3818}}
  - {k: 20, grouping: Distant-Different, cnn: {cosine: 0.8706, pearson: 0.5221, euclidean: 1.2670}, multimodal: {cosine: 0.8810, pearson: 0.3733, euclidean: 1.3055}}
  - {k: 100, grouping: Close-Same,        cnn: {cosine: 0.9950, pearson: 0.9466, euclidean: 0.6671}, multimodal: {cosine: 0.9414, pearson: 0.7297, euclidean: 1.4507}}
  - {k: 100, grouping: Close-Different,   cnn: {cosine: 0.9862, pearson: 0.8493, euclidean: 1.1330}, multimodal: {cosine: 0.8369, pearson: 0.3686, euclidean: 2.4124}}
  - {k: 100, grouping: Distant-Same,      cnn: {cosine: 0.9817, pearson: 0.7963, euclidean: 1.3322}, multimodal: {cosine: 0.7857, pearson: 0.2309, euclidean: 2.8421}}
  - {k: 100, grouping: Distant-Different, cnn: {cosine: 0.9827, pearson: 0.8060, euclidean: 1.3191}, multimodal: {cosine: 0.8030, pearson: 0.2689, euclidean: 2.7283}}

wall_tests:  # Independent two-sample t-tests, same side vs opposite side (paper 4.4-4.5)
  # t and p as printed, as text: their last digit is how precisely the paper gives them
  # ("0.070" is 0.0695 to 0.0705, where the number 0.07 would say 0.065 to 0.075).
  - {experiment: walls,         metric: cosine,    t: "5.60",  p: "1.99e-6"}
  - {experiment: walls,         metric: euclidean, t: "-6.92", p: "3.16e-8"}
  - {experiment: wall_addition, metric: cosine,    t: "3.97",  p: "0.0003"}
  - {experiment: wall_addition, metric: euclidean, t: "-5.20", p: "7.07e-6"}
  - {experiment: wall_removal,  metric: cosine,    t: "1.87",  p: "0.070"}
  - {experiment: wall_removal,  metric: euclidean, t: "-1.60", p: "0.119"}

# Claims of the paper's text, each checked against this run's tables. `check` names a
# rule of vpce.analysis.claims; its other keys are that rule's parameters.
alpha: 0.05
claims:
  - id: mm_silhouette_above_cnn
    text: "Multimodal features give a higher silhouette than CNN features at every k (Table 1)"
    check: {rule: method_better_at_every_k, metric: silhouette, better: higher, winner: multimodal}
  - id: mm_dbi_below_cnn
    text: "Multimodal features give a lower Davies-Bouldin index than CNN features at every k (Table 1)"
    check: {rule: method_better_at_every_k, metric: davies_bouldin, better: lower, winner: multimodal}
  - id: silhouette_peaks_at_largest_k
    text: "Silhouette is highest at the largest k, for both feature types (Table 1)"
    check: {rule: extreme_at_largest_k, metric: silhouette, extreme: max}
  - id: dbi_lowest_at_largest_k
    text: "Davies-Bouldin is lowest at the largest k, for both feature types (Table 1)"
    check: {rule: extreme_at_largest_k, metric: davies_bouldin, extreme: min}
  - id: chi_decreases_with_k
    text: "Calinski-Harabasz decreases as k grows, for both feature types (Table 1)"
    check: {rule: monotone_in_k, metric: calinski_harabasz, direction: decreasing}
  - id: close_same_most_similar
    text: "Close-Same is the most similar group (highest cosine and Pearson, lowest Euclidean) for every method and k (Table 2)"
    check: {rule: grouping_is_best, grouping: Close-Same}
  - id: cnn_gap_larger
    text: "The Close-Same vs Distant-Different cosine gap is larger for CNN than for multimodal features at k = 10 and 20 (Table 2)"
    check: {rule: gap_larger_for_method, method: cnn, other: multimodal, metric: cosine, high: Close-Same, low: Distant-Different, ks: [10, 20]}
  # The wall claims form one family, Holm-corrected together. Each names its primary
  # endpoint: on the inference probe set (8 positions a side), the permutation of whole
  # positions' side labels of the separation-adjusted effect (p), and the model with
  # crossed position effects and separation (effect and 95 % CI); both metrics must agree.
  - id: walls_separate
    text: "Same-side activation patterns are more similar than opposite-side ones across a wall, beyond what the positions' separation explains (4.4; paper: pair-level t-test, p < 0.05)"
    check:
      rule: wall_effect
      experiment: walls
      condition: before
      direction: separates
      endpoint: {probe_role: inference, test: position_permutation_adjusted, interval: position_model_adjusted, metrics: [cosine, euclidean]}
  - id: wall_addition_separates
    text: "Adding a wall increases the same- vs opposite-side separation (position-level change after minus before above 0 in similarity, CI excluding 0) (4.5; paper: after the addition, p < 0.05)"
    check:
      rule: wall_effect
      experiment: wall_addition
      condition: change
      direction: increase
      endpoint: {probe_role: inference, test: position_permutation_adjusted, interval: position_model_adjusted, metrics: [cosine, euclidean]}
  - id: wall_removal_reduces
    text: "Removing wall 1 reduces the same- vs opposite-side separation (position-level change below 0 in similarity, CI excluding 0) (4.5; paper: after the removal, no longer significant, p >= 0.05)"
    check:
      rule: wall_effect
      experiment: wall_removal
      condition: change
      direction: decrease
      endpoint: {probe_role: inference, test: position_permutation_adjusted, interval: position_model_adjusted, metrics: [cosine, euclidean]}
