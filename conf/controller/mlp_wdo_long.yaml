# The learned baseline at the fusion navigator's tuning time instead of its budget: its rollouts cost
# about an eighth of the navigator's, so 8 x the iterations (128 x 20 evaluations) take about as long
# as controller=fusion_wdo_tune's 16 x 20 (docs/baselines.md).
defaults:
  - mlp_wdo
  - _self_
name: mlp_wdo_long
label: MLP-WDO, 8x budget (178 parameters)
max_iter: 127
