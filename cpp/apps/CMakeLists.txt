# psofnn_rt is added by the control-loop work.
