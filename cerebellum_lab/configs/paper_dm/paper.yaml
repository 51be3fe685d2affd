# @package _global_
# The paper experiments with the paper's DM (controller/dm_paper.yaml inside controller/dm_cb.yaml): their
# "without CB" is the paper's map. The default; paper_dm=best runs them with the better map.
