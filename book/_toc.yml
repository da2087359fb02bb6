format: jb-book
root: book/intro
parts:
  - caption: Results
    chapters:
      - file: notebooks/overview
  - caption: Background
    numbered: true
    chapters:
      - file: book/chapters/background/mdp
      - file: notebooks/background/mdp_experiments
  - caption: "Part I: Proto-value functions (thesis 000)"
    numbered: true
    chapters:
      - file: book/chapters/pvf/index
      - file: book/chapters/pvf/transfer
      - file: book/chapters/pvf/lspi
      - file: book/chapters/pvf/pvf_theory
      - file: book/chapters/pvf/contributions
      - file: notebooks/pvf/environment
      - file: notebooks/pvf/graphs_domain
      - file: notebooks/pvf/graphs_policy
      - file: notebooks/pvf/goal_transfer
      - file: notebooks/pvf/domain_transfer
      - file: notebooks/pvf/ablation
      - file: notebooks/pvf/beyond
      - file: notebooks/pvf/conclusions
  - caption: "Part II: Map-less navigation with DDPG (thesis 001)"
    numbered: true
    chapters:
      - file: book/chapters/navigation/index
      - file: book/chapters/navigation/mapless
      - file: book/chapters/navigation/rl_background
      - file: book/chapters/navigation/ddpg_theory
      - file: book/chapters/navigation/scenario
      - file: notebooks/navigation/environment
      - file: notebooks/navigation/agent
      - file: notebooks/navigation/training
      - file: notebooks/navigation/ladder
      - file: notebooks/navigation/evaluation
      - file: notebooks/navigation/ablations
      - file: notebooks/navigation/deployment
      - file: notebooks/navigation/conclusions
  - caption: "Part III: Batch RL for highway driving (thesis 002)"
    numbered: true
    chapters:
      - file: book/chapters/highway/index
      - file: book/chapters/highway/batch_rl
      - file: notebooks/highway/fqi_trees
      - file: book/chapters/highway/driving
      - file: book/chapters/highway/deeptraffic
      - file: notebooks/highway/deeptraffic
      - file: notebooks/highway/dqn
      - file: notebooks/highway/fqi_experiments
      - file: notebooks/highway/highway_env
      - file: notebooks/highway/conclusions
  - caption: Back matter
    chapters:
      - file: book/execution
      - file: book/bibliography
