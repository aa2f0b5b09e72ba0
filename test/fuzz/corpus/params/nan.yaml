rig:
  levitating:
    turns: nan
