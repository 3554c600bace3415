# Gains written by `pcenv tune` (pcenv/evaluation/tuning.py); do not edit by hand.
pcenv/DoublePantograph-v0:
  frame:
    repetitive:
      _tuned:
        command: pcenv tune --env pcenv/DoublePantograph-v0 --controller repetitive --env-kwarg actuator.location=frame
          --out /work/main/runs/tuned-double-repetitive-frame.yaml
        date: '2026-12-21'
        env_kwargs:
          actuator:
            location: frame
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.18032625741968789
        objective: 0.8525550970533063
        passive_std_N:
        - 36.42353618824809
        - 31.09056340186264
        - 54.72122871377563
        - 55.891758347778556
        - 69.67779881250253
        - 72.80008329197194
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: frame
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 2
          n_spans: 17
          pantograph: hybrid
          parameters_sha256: 22ef63464aedbb73
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.6722288396336183
      cutoff_hz: 20.0
      harmonics: 12
      kp: 0.016389409574477876
      leak: 0.0
      max_hz: 10.269571465216357
      min_gain: 0.05
      mu: 0.0024288947966077013
      response_hz:
      - 0.5
      - 1.0
      - 1.5
      - 2.0
      - 3.0
      - 4.0
      - 5.0
      - 6.0
      - 7.0
      - 8.0
      - 9.0
      - 10.0
      - 11.0
      - 12.0
      - 13.0
      - 14.0
      - 16.0
      - 18.0
      - 20.0
      - 22.0
      - 25.0
      response_im:
      - - -0.3065724445351117
        - -0.402225290216357
        - -0.6327972507216952
        - -0.8973593245752725
        - -0.9436610147232358
        - -0.6641467200963627
        - -0.9062227854966102
        - -0.10749597275200606
        - 0.2755304920017331
        - 0.397849579250272
        - 0.3910022104436969
        - 0.4450822544099185
        - 0.6180949462746278
        - 0.45848943842520856
        - -0.36691713411554777
        - -0.1692699144542487
        - -0.06111878145350985
        - -0.01558978392403388
        - -0.0056532522651278685
        - -0.0019220473392296243
        - 0.0001929158687514572
      - - -0.33440412076753834
        - -0.24576656024568672
        - -0.9432144595464909
        - -1.2162147485341783
        - -1.3008831502207638
        - -0.8945904963642726
        - -0.8093525272353631
        - -0.11163197133907617
        - 0.3104737343283764
        - 0.3363809950521306
        - 0.45941886238869767
        - 0.49661411468313005
        - 0.5524034724231341
        - 0.48455491186811167
        - -0.31639851200846025
        - -0.10868901431695645
        - -0.056146671019981644
        - -0.014474708498215999
        - -0.007900429097247292
        - -0.0009072236893252475
        - -0.0008805896154722274
      response_re:
      - - 1.0312765967840873
        - 0.8292342136201682
        - 0.8746925474778202
        - 0.5836726023565127
        - 0.1309986309537589
        - -0.4973437504166336
        - -0.7544576437345084
        - -0.889157874272571
        - -0.612866190546598
        - -0.4110569961252668
        - -0.20529576162234467
        - -0.15835717273427974
        - 0.1012024543115735
        - 1.0023259388022159
        - 0.234718142506519
        - 0.03265675124164411
        - -0.0178844114208424
        - -0.015589067842987194
        - -0.008543720547061796
        - -0.005763050715626619
        - -0.002860271745038086
      - - 1.0505262791345933
        - 0.623398724147137
        - 0.622197520281353
        - 0.806589681190161
        - 0.25761344581605017
        - -0.4346187199490187
        - -0.8802198672128482
        - -0.839972344425223
        - -0.6540161041301413
        - -0.37401940658065624
        - -0.18873284957080838
        - -0.06951609335444273
        - -0.017197445866437656
        - 1.01365490060844
        - 0.0799642232538422
        - -0.04682337127229228
        - -0.03510197576931898
        - -0.023310540926189883
        - -0.007955128196122804
        - -0.005957008809804169
        - -0.003017087029246512
    skyhook:
      _tuned:
        command: pcenv tune --env pcenv/DoublePantograph-v0 --controller skyhook --env-kwarg actuator.location=frame
          --out /work/main/runs/tuned-double-skyhook-frame.yaml
        date: '2026-12-21'
        env_kwargs:
          actuator:
            location: frame
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.12893770186553025
        objective: 0.7807689533747132
        passive_std_N:
        - 36.42353618824809
        - 31.09056340186264
        - 54.72122871377563
        - 55.891758347778556
        - 69.67779881250253
        - 72.80008329197194
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: frame
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 2
          n_spans: 17
          pantograph: hybrid
          parameters_sha256: 22ef63464aedbb73
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.651831251509183
      c_Ns_m: 376.9411094143322
      k_N_m: 16.43100102088857
  head:
    lqg:
      _tuned:
        command: pcenv tune --env pcenv/DoublePantograph-v0 --controller lqg --env-kwarg actuator.location=head
          --out /work/main/runs/tuned-double-lqg-head.yaml
        date: '2026-12-21'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.2393590699704543
        objective: 0.8146638496331794
        passive_std_N:
        - 36.42353618824809
        - 31.09056340186264
        - 54.72122871377563
        - 55.891758347778556
        - 69.67779881250253
        - 72.80008329197194
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 2
          n_spans: 17
          pantograph: hybrid
          parameters_sha256: 22ef63464aedbb73
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.5753047796627251
      modes: 3
      q_force: 1.0
      r_force: 0.07079501320869497
      wire_memory_s: 2.2888149748162383
      wire_noise_m: 0.009809114575979527
      wire_stiffness_N_m: 0.0
    pid:
      _tuned:
        command: pcenv tune --env pcenv/DoublePantograph-v0 --controller pid --env-kwarg actuator.location=head
          --out /work/main/runs/tuned-double-pid-head.yaml
        date: '2026-12-21'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.5831323808586936
        objective: 1.4180104903552417
        passive_std_N:
        - 36.42353618824809
        - 31.09056340186264
        - 54.72122871377563
        - 55.891758347778556
        - 69.67779881250253
        - 72.80008329197194
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 2
          n_spans: 17
          pantograph: hybrid
          parameters_sha256: 22ef63464aedbb73
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.8348781094965482
      cutoff_hz: 91.55259899264959
      kd: 0.004986049678946055
      ki: 0.09236365695650714
      kp: 0.5212542345047941
    repetitive:
      _tuned:
        command: pcenv tune --env pcenv/DoublePantograph-v0 --controller repetitive --env-kwarg actuator.location=head
          --out runs/tuned-double-repetitive-head.yaml
        date: '2026-12-21'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.16828985063880372
        objective: 0.7189618966635254
        passive_std_N:
        - 36.42353618824809
        - 31.09056340186264
        - 54.72122871377563
        - 55.891758347778556
        - 69.67779881250253
        - 72.80008329197194
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 2
          n_spans: 17
          pantograph: hybrid
          parameters_sha256: 22ef63464aedbb73
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.5506720460247215
      cutoff_hz: 20.0
      harmonics: 14
      kp: 0.07832380010563225
      leak: 0.0
      max_hz: 20.952944952588396
      min_gain: 0.05
      mu: 0.0021114194378278038
      response_hz:
      - 0.5
      - 1.0
      - 1.5
      - 2.0
      - 3.0
      - 4.0
      - 5.0
      - 6.0
      - 7.0
      - 8.0
      - 9.0
      - 10.0
      - 11.0
      - 12.0
      - 13.0
      - 14.0
      - 16.0
      - 18.0
      - 20.0
      - 22.0
      - 25.0
      response_im:
      - - -0.25879604598604816
        - -0.3119558539464707
        - -0.44202588684875216
        - -0.5639938687451365
        - -0.38904091782401007
        - -0.14597020303611752
        - 0.1266395466097486
        - -0.20273165651465286
        - -0.5126283591248251
        - -0.6915339684434081
        - -0.6426676138803492
        - -0.649996541136749
        - -0.6374469939601554
        - -0.4088276442541401
        - -0.7376780618926724
        - -0.7550740335164743
        - -0.6112199620006368
        - -0.2995930474789695
        - -0.20191725046127396
        - -0.11338521864551006
        - -0.04248477226969688
      - - -0.2875087441238359
        - -0.18639560212414913
        - -0.7364463585434393
        - -0.7708345237797639
        - -0.4298207753685633
        - -0.15614736901037352
        - 0.08488601528050173
        - -0.23249569988841512
        - -0.5546222256609641
        - -0.6060129393825262
        - -0.7202789829820332
        - -0.6622759852175755
        - -0.5317438041485567
        - -0.4141455806530628
        - -0.45006197759542443
        - -0.4313059895658896
        - -0.5379119440888996
        - -0.2577126048495735
        - -0.2686908822245105
        - -0.05748460165149048
        - -0.0894903568930598
      response_re:
      - - 1.0283011630379701
        - 0.8043921423120566
        - 0.8205909296149287
        - 0.564206254049553
        - 0.26950135008400616
        - 0.11008566606150152
        - 0.4605175004734157
        - 0.8009127636081042
        - 0.6805973319291507
        - 0.5161840990215159
        - 0.3079265823416648
        - 0.20331808844616941
        - -0.02039897996708538
        - 0.22357188066193248
        - 0.07438991680891763
        - -0.12977044014624062
        - -0.3221900480795468
        - -0.41977031739163584
        - -0.3533201635257262
        - -0.38506963399592103
        - -0.31992209387770587
      - - 1.0487327225204153
        - 0.6018708209434627
        - 0.6376895645762017
        - 0.7795323446855826
        - 0.38364618158064423
        - 0.14900764237556086
        - 0.44573235926427734
        - 0.7628321293891155
        - 0.7183100648589988
        - 0.5116548721140466
        - 0.28226238564890127
        - 0.052392123536182875
        - 0.09566127086878519
        - 0.2363816697794448
        - -0.09638133820964968
        - -0.2678892650069304
        - -0.477428565786692
        - -0.5292594857149042
        - -0.2921292093070822
        - -0.2910349016584324
        - -0.333605249363
    skyhook:
      _tuned:
        command: pcenv tune --env pcenv/DoublePantograph-v0 --controller skyhook --env-kwarg actuator.location=head
          --out /work/main/runs/tuned-double-skyhook-head.yaml
        date: '2026-12-21'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.3768668385070659
        objective: 1.2618679982103376
        passive_std_N:
        - 36.42353618824809
        - 31.09056340186264
        - 54.72122871377563
        - 55.891758347778556
        - 69.67779881250253
        - 72.80008329197194
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 2
          n_spans: 17
          pantograph: hybrid
          parameters_sha256: 22ef63464aedbb73
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.8794229684761854
      c_Ns_m: 100.0
      k_N_m: 300.0
pcenv/Pantograph-v0:
  frame:
    lqg:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller lqg --env-kwarg actuator.location=frame
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: frame
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.12546448515137434
        objective: 0.8135383918102236
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: frame
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.688073906658849
      modes: 3
      q_force: 1.0
      r_force: 0.07079501320869497
      wire_memory_s: 4.577629949632477
      wire_noise_m: 0.0049045572879897635
      wire_stiffness_N_m: 0.0
    pid:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller pid --env-kwarg actuator.location=frame
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: frame
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.362521303304985
        objective: 1.310004840554032
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: frame
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.947483537249047
      cutoff_hz: 183.10519798529918
      kd: 0.004986049678946055
      ki: 0.09236365695650714
      kp: 0.26062711725239707
    repetitive:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller repetitive --env-kwarg actuator.location=frame
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: frame
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.14213539728940858
        objective: 0.8822312440076647
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: frame
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.7400958467182561
      cutoff_hz: 20.0
      harmonics: 18
      kp: 0.17263578446997732
      leak: 0.0
      max_hz: 11.951850601236819
      min_gain: 0.05
      mu: 0.0032929649387237795
      response_hz:
      - 0.5
      - 1.0
      - 1.5
      - 2.0
      - 3.0
      - 4.0
      - 5.0
      - 6.0
      - 7.0
      - 8.0
      - 9.0
      - 10.0
      - 11.0
      - 12.0
      - 13.0
      - 14.0
      - 16.0
      - 18.0
      - 20.0
      - 22.0
      - 25.0
      response_im:
      - - -0.31449045480759164
        - -0.3909847760179308
        - -0.628428381817213
        - -0.8927704020109777
        - -0.9518369598427695
        - -0.6727496525641121
        - -0.9158668144743045
        - -0.10444473723514472
        - 0.2744827341542076
        - 0.4011161121616432
        - 0.39331226390942764
        - 0.4445135736462558
        - 0.6209721292516456
        - 0.4648277392310618
        - -0.3690443092977587
        - -0.15618222714787497
        - -0.06199564402668382
        - -0.01625545935942492
        - -0.005758100042301014
        - -0.0015726405853620094
        - 2.7423362786999784e-05
      response_re:
      - - 1.0363104375077679
        - 0.8361085383170366
        - 0.8747590757666031
        - 0.5854113193565552
        - 0.12281436712373374
        - -0.48091232505232107
        - -0.7447480732984154
        - -0.8920323014927005
        - -0.6147900869881538
        - -0.40786342770257705
        - -0.2053634555733678
        - -0.15751959465980694
        - 0.10309899782420906
        - 0.9970552748718864
        - 0.23518996315757082
        - 0.028869352920622388
        - -0.016746501381105342
        - -0.01666332215651905
        - -0.007923349232511223
        - -0.0061169356295243445
        - -0.002614240003052564
    skyhook:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller skyhook --env-kwarg actuator.location=frame
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: frame
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.10926081968396849
        objective: 0.7187340229848557
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: frame
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.6094732033008872
      c_Ns_m: 1507.7644376573287
      k_N_m: 16.43100102088857
  head:
    lqg:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller lqg --env-kwarg actuator.location=head
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.24213809753556617
        objective: 0.8568252444542881
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.614687146918722
      modes: 5
      q_force: 1.0
      r_force: 0.14159002641738994
      wire_memory_s: 2.2888149748162383
      wire_noise_m: 0.019618229151959054
      wire_stiffness_N_m: 0.0
    pid:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller pid --env-kwarg actuator.location=head
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.33658902434882493
        objective: 1.1422919247168546
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.8057029003680297
      cutoff_hz: 183.10519798529918
      kd: 0.00997209935789211
      ki: 0.09236365695650714
      kp: 0.5212542345047941
    repetitive:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller repetitive --env-kwarg actuator.location=head
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.1328732437988037
        objective: 0.7348660993175743
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.6019928555187707
      cutoff_hz: 20.0
      harmonics: 14
      kp: 0.07832380010563225
      leak: 0.0
      max_hz: 41.90588990517679
      min_gain: 0.05
      mu: 0.0021114194378278038
      response_hz:
      - 0.5
      - 1.0
      - 1.5
      - 2.0
      - 3.0
      - 4.0
      - 5.0
      - 6.0
      - 7.0
      - 8.0
      - 9.0
      - 10.0
      - 11.0
      - 12.0
      - 13.0
      - 14.0
      - 16.0
      - 18.0
      - 20.0
      - 22.0
      - 25.0
      response_im:
      - - -0.2650997688472069
        - -0.3005852168668806
        - -0.43995988828692845
        - -0.559289743345798
        - -0.3962891478704945
        - -0.15213436482483428
        - 0.11833873349075422
        - -0.20383151024369353
        - -0.5124887454571503
        - -0.6971593812990515
        - -0.6408960763889133
        - -0.6428687492571156
        - -0.6278053019923826
        - -0.412809385901259
        - -0.7300559186646655
        - -0.7495149191030073
        - -0.6247712526558848
        - -0.29821368170144835
        - -0.20866249125298944
        - -0.12434094762678995
        - -0.04266792890497687
      response_re:
      - - 1.031326868603477
        - 0.8103349889112663
        - 0.8188744065513897
        - 0.5649816084974323
        - 0.27471562122352533
        - 0.12268177690000329
        - 0.46834086639225503
        - 0.7984825451574542
        - 0.6763689756013106
        - 0.5034523345167371
        - 0.3026309984906235
        - 0.20843596387281296
        - -0.004884722133490217
        - 0.22539636757894624
        - 0.0747609031838123
        - -0.10392801468466689
        - -0.30203726275963594
        - -0.42841984018344503
        - -0.34087553257495495
        - -0.3769056025655002
        - -0.31996578314709073
    skyhook:
      _tuned:
        command: pcenv tune --env pcenv/Pantograph-v0 --controller skyhook --env-kwarg actuator.location=head
        date: '2026-12-17'
        env_kwargs:
          actuator:
            location: head
          surface_irregularity:
            bump_height_m:
            - 0.002
            - 0.008
            bump_length_m:
            - 0.5
            - 2.0
            n_bumps:
            - 0
            - 2
            profile_rms_m:
            - 0.0
            - 0.002
          tension_scale:
          - 0.95
          - 1.05
          tension_scale_levels: 3
          uplift_scale:
          - 0.9
          - 1.1
        loss_pct: 0.29770182071008855
        objective: 1.1943318922006279
        passive_std_N:
        - 27.629907406940866
        - 24.912737109232193
        - 52.70580989129654
        - 55.54331838338212
        - 68.92828229523928
        - 73.60766190964846
        plant:
          actuator:
            delay_s: 0.005
            lag_s: 0.005
            location: head
            max_force_N: 150.0
            rate_limit_N_s: null
          catenary: seed
          control_dt_s: 0.002
          dt_s: 0.001
          n_pantographs: 1
          n_spans: 10
          pantograph: hybrid
          parameters_sha256: f15235d8df1787fa
        seeds:
        - 0
        - 1
        speeds_kmh:
        - 270.0
        - 330.0
        - 390.0
        std_ratio: 0.8699077990377478
      c_Ns_m: 100.0
      k_N_m: 300.0
