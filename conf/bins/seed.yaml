# Christian et al. (2019), Table 1: overlapping training ranges, disjoint operational ranges (deg).
- {train_deg: [0, 34], operational_deg: [0, 30]}
- {train_deg: [26, 60], operational_deg: [30, 56]}
- {train_deg: [52, 86], operational_deg: [56, 82]}
- {train_deg: [78, 112], operational_deg: [82, 108]}
- {train_deg: [104, 138], operational_deg: [108, 134]}
