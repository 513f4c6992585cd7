MODULE CarDoorPath
    ! rapidgen's built-in car-door S path: three vertical passes joined by two turns,
    ! covered left to right in 6 s. TCP on the surface, spray axis along the normal,
    ! phi = 0 (ZYZ) about the spray axis: the orientation an offline planner exports.
    ! Units: mm, orient [q1,q2,q3,q4] scalar first. Not every target is reachable with
    ! phi = 0 (see the comments): that is what rapidgen's RedTarget fixes.

    ! The spray gun: rapidgen's ASSUMED spray gun (the RB1000-WSC geometry is not public): spray axis 60 deg from flange z about flange y, TCP 200 mm out along it
    PERS tooldata tSprayGun := [TRUE,[[173.205,0,200],[0.866025,0,0.5,0]],[1.5,[60,0,80],[1,0,0,0],0,0,0]];
    ! Path speed: the whole path in 6 s.
    CONST speeddata vPath := [256.1,500,5000,1000];

    CONST robtarget p001 := [[636.44434,250,699.1907],[0.84883076,0.043636333,0.5220617,-0.0709492],[-2,0,1,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p002 := [[642.3161,250,687.8064],[0.85012496,0.043580223,0.51991385,-0.071259186],[-2,0,1,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p003 := [[648.246,250,676.4523],[0.8514145,0.043523423,0.5177613,-0.07157058],[-2,0,1,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p004 := [[654.2338,250,665.12854],[0.85269916,0.04346594,0.51560414,-0.07188338],[-2,0,1,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p005 := [[660.27954,250,653.83563],[0.8539789,0.04340777,0.51344264,-0.07219759],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p006 := [[666.38293,250,642.57385],[0.8552535,0.043348927,0.51127696,-0.072513185],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p007 := [[672.5439,250,631.3434],[0.8565229,0.04328941,0.5091073,-0.07283018],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p008 := [[678.76227,250,620.14465],[0.8577871,0.043229237,0.50693375,-0.07314857],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p009 := [[685.0379,250,608.9779],[0.8590458,0.043168403,0.5047566,-0.07346835],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p010 := [[691.3707,250,597.8435],[0.86029893,0.043106917,0.502576,-0.073789515],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p011 := [[697.7605,250,586.74164],[0.86154646,0.04304479,0.5003921,-0.07411206],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p012 := [[704.20703,250,575.67267],[0.86278826,0.042982023,0.49820504,-0.07443599],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p013 := [[710.7102,250,564.6369],[0.86402416,0.042918626,0.4960151,-0.074761294],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p014 := [[717.26984,250,553.6346],[0.8652541,0.042854607,0.49382243,-0.07508797],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p015 := [[723.88574,250,542.66595],[0.866478,0.042789973,0.49162722,-0.07541602],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p016 := [[730.55774,250,531.7314],[0.8676957,0.04272473,0.48942965,-0.07574544],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p017 := [[737.2856,250,520.8311],[0.86890715,0.042658884,0.4872299,-0.076076224],[-2,-1,1,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p018 := [[744.0691,250,509.9654],[0.87011224,0.04259245,0.48502818,-0.07640837],[-2,-1,1,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p019 := [[750.9081,250,499.1345],[0.87131083,0.04252543,0.48282468,-0.076741874],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p020 := [[757.8023,250,488.33868],[0.8725029,0.042457834,0.48061955,-0.07707673],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p021 := [[764.73175,249.85233,477.56827],[0.8736942,0.0423649,0.4784118,-0.07736842],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p022 := [[771.53766,248.5775,466.7984],[0.8749188,0.042082947,0.47620153,-0.07731845],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p023 := [[778.1279,246.00697,456.1262],[0.8761721,0.04158527,0.47400892,-0.07686745],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p024 := [[784.43414,242.1668,445.66577],[0.8774406,0.04087774,0.47185686,-0.07601413],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p025 := [[790.39166,237.09692,435.52975],[0.8787099,0.03996839,0.46976814,-0.07476161],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p026 := [[795.9404,230.85088,425.8275],[0.8799652,0.0388673,0.4677653,-0.073117584],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p027 := [[801.0254,223.49498,416.66397],[0.8811911,0.03758644,0.46587023,-0.07109455],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p028 := [[805.5969,215.10753,408.13828],[0.882372,0.03613953,0.46410397,-0.06870984],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p029 := [[809.61145,205.77774,400.34247],[0.8834926,0.03454185,0.4624864,-0.06598566],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p030 := [[813.03143,195.60464,393.36047],[0.88453764,0.03281005,0.46103594,-0.06294894],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p031 := [[815.82587,184.6959,387.26724],[0.8854928,0.030961975,0.45976946,-0.059631206],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p032 := [[817.9699,173.16652,382.12787],[0.8863448,0.029016452,0.45870176,-0.0560682],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p033 := [[819.4452,161.13751,377.99695],[0.8870815,0.026993133,0.45784557,-0.05229953],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p034 := [[820.23975,148.73479,374.91815],[0.8876924,0.024912298,0.45721123,-0.048368137],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p035 := [[820.3479,136.0877,372.92374],[0.8881689,0.022794688,0.45680657,-0.044319704],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p036 := [[819.7704,123.32787,372.03424],[0.88850427,0.02066134,0.45663676,-0.040201947],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p037 := [[818.5138,110.58781,372.25842],[0.8886941,0.018533407,0.45670414,-0.036063895],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p038 := [[816.591,97.99972,373.5931],[0.88873637,0.01643201,0.4570083,-0.031955052],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p039 := [[814.02075,85.69416,376.0233],[0.88863105,0.014378053,0.45754597,-0.027924592],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p040 := [[810.82764,73.79879,379.52228],[0.88838077,0.012392068,0.4583111,-0.024020528],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p041 := [[807.0419,62.437107,384.05206],[0.88799006,0.010494034,0.45929495,-0.02028892],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p042 := [[802.6993,51.727165,389.56366],[0.8874657,0.0087032085,0.46048614,-0.01677314],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p043 := [[797.84094,41.78042,395.99774],[0.8868162,0.007037948,0.46187106,-0.013513222],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p044 := [[792.513,32.700558,403.28525],[0.88605165,0.0055155368,0.46343377,-0.010545305],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p045 := [[786.7665,24.582426,411.34818],[0.88518345,0.004152008,0.46515647,-0.007901188],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p046 := [[780.6566,17.511017,420.10052],[0.8842242,0.0029619753,0.46701974,-0.0056080073],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p047 := [[774.2431,11.560592,429.4492],[0.8831869,0.0019584678,0.4690027,-0.0036880237],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p048 := [[767.589,6.793877,439.29492],[0.88208526,0.0011527722,0.47108337,-0.0021585212],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p049 := [[760.76056,3.261389,449.53366],[0.8809333,0.0005542865,0.473239,-0.0010318031],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p050 := [[753.82666,1.0008814,460.0574],[0.8797447,0.0001703843,0.47544622,-0.00031527158],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p051 := [[746.8583,0.036914065,470.75552],[0.8785332,6.2944264E-06,0.47768137,-1.1576466E-05],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p052 := [[739.9222,0,481.52414],[0.8773109,0,0.47992247,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p053 := [[733.0411,0,492.3283],[0.876082,0,0.4821621,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p054 := [[726.2152,0,503.1675],[0.87484664,0,0.48439994,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p055 := [[719.4449,0,514.04144],[0.8736049,0,0.4866359,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p056 := [[712.7303,0,524.9499],[0.87235683,0,0.4888697,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p057 := [[706.07166,0,535.8926],[0.8711025,0,0.49110118,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p058 := [[699.46906,0,546.8692],[0.8698422,0,0.49333012,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p059 := [[692.92285,0,557.8795],[0.86857575,0,0.49555638,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p060 := [[686.4331,0,568.9232],[0.8673035,0,0.49777973,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p061 := [[680,0,580],[0.8660254,0,0.5,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p062 := [[673.6238,0,591.1096],[0.8647416,0,0.502217,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p063 := [[667.3045,0,602.2518],[0.8634523,0,0.5044305,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p064 := [[661.0424,0,613.4261],[0.8621575,0,0.5066403,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p065 := [[654.83765,0,624.6324],[0.86085737,0,0.50884634,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p066 := [[648.69037,0,635.8703],[0.85955197,0,0.5110483,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p067 := [[642.60065,0,647.1395],[0.8582415,0,0.51324606,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p068 := [[636.5687,0,658.4398],[0.856926,0,0.51543945,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p069 := [[630.5946,0,669.77075],[0.8556056,0,0.51762825,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p070 := [[624.6785,0,681.1321],[0.85428053,0,0.5198123,0],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p071 := [[618.8207,-0.036914065,692.5232],[0.85295075,-6.483214E-06,0.5219914,1.0593782E-05],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p072 := [[613.04004,-1.0008814,703.90704],[0.8516208,-0.00017601106,0.52415824,0.0002859722],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p073 := [[607.3931,-3.261389,715.1738],[0.8503031,-0.0005742534,0.5262921,0.00092779176],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p074 := [[601.9403,-6.793877,726.2068],[0.84901065,-0.0011976805,0.52837086,0.001924488],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p075 := [[596.7407,-11.560592,736.89233],[0.84775543,-0.0020403208,0.5303734,0.003261274],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p076 := [[591.8513,-17.511017,747.1209],[0.84654874,-0.003093797,0.53227943,0.0049204417],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p077 := [[587.3265,-24.582426,756.7884],[0.8454011,-0.0043473905,0.5340699,0.006881662],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p078 := [[583.21704,-32.700558,765.7965],[0.8443221,-0.0057881353,0.535727,0.009122277],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p079 := [[579.5698,-41.78042,774.0544],[0.8433204,-0.007400943,0.53723454,0.011617582],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p080 := [[576.42694,-51.727165,781.4789],[0.84240395,-0.009168759,0.5385776,0.014341106],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p081 := [[573.8251,-62.437107,787.9955],[0.84157974,-0.011072746,0.53974336,0.017264869],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p082 := [[571.79504,-73.79879,793.53894],[0.840854,-0.013092493,0.5407205,0.02035964],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p083 := [[570.3614,-85.69416,798.0537],[0.8402321,-0.015206256,0.54149985,0.023595177],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p084 := [[569.5419,-97.99972,801.49475],[0.83971876,-0.017391209,0.54207397,0.026940461],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p085 := [[569.3474,-110.58781,803.8273],[0.83931774,-0.019623712,0.54243773,0.030363908],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p086 := [[569.78156,-123.32787,805.0276],[0.8390322,-0.021879598,0.5425879,0.033833575],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p087 := [[570.84064,-136.0877,805.083],[0.8388644,-0.024134452,0.54252326,0.037317354],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p088 := [[572.5138,-148.73479,803.99207],[0.8388159,-0.026363896,0.54224485,0.040783156],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p089 := [[574.7828,-161.13751,801.7646],[0.83888763,-0.02854388,0.5417557,0.04419909],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p090 := [[577.6226,-173.16652,798.4215],[0.8390795,-0.030650947,0.5410607,0.047533635],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p091 := [[581.00146,-184.6959,793.99506],[0.83939064,-0.03266251,0.540167,0.050755803],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p092 := [[584.88116,-195.60464,788.5284],[0.8398195,-0.0345571,0.5390833,0.053835325],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p093 := [[589.2177,-205.77774,782.07556],[0.8403633,-0.03631461,0.5378206,0.056742843],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p094 := [[593.96185,-215.10753,774.701],[0.8410188,-0.037916526,0.53639114,0.05945011],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p095 := [[599.0596,-223.49498,766.47906],[0.84178126,-0.03934613,0.5348091,0.061930194],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p096 := [[604.45294,-230.85088,757.49365],[0.8426453,-0.04058869,0.5330903,0.06415775],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p097 := [[610.08093,-237.09692,747.83716],[0.84360427,-0.04163163,0.53125155,0.06610921],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p098 := [[615.88025,-242.1668,737.60974],[0.8446505,-0.04246465,0.5293113,0.06776313],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p099 := [[621.78613,-246.00697,726.9182],[0.8457752,-0.043079834,0.5272889,0.069100365],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p100 := [[627.7334,-248.5775,715.87476],[0.8469686,-0.0434717,0.52520454,0.07010443],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p101 := [[633.65735,-249.85233,704.5957],[0.8482197,-0.04363724,0.5230793,0.07076168],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p102 := [[639.52014,-250,693.2094],[0.8495109,-0.04360696,0.5209345,0.07111178],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p103 := [[645.4225,-250,681.84094],[0.85080266,-0.043550488,0.51878417,0.07142251],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p104 := [[651.3828,-250,670.50275],[0.85208964,-0.043493327,0.51662916,0.071734644],[1,-1,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p105 := [[657.401,-250,659.1952],[0.85337174,-0.04343548,0.51446974,0.07204819],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p106 := [[663.477,-250,647.9186],[0.85464877,-0.043376956,0.51230603,0.07236312],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p107 := [[669.61066,-250,636.6732],[0.85592073,-0.04331776,0.5101382,0.07267945],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p108 := [[675.80176,-250,625.45935],[0.8571874,-0.0432579,0.5079665,0.07299718],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p109 := [[682.0503,-250,614.2774],[0.8584487,-0.043197375,0.50579107,0.0733163],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p110 := [[688.35596,-250,603.12756],[0.8597045,-0.0431362,0.50361204,0.07363681],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p111 := [[694.7187,-250,592.0102],[0.8609547,-0.043074377,0.5014297,0.0739587],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p112 := [[701.1383,-250,580.9256],[0.86219925,-0.04301191,0.4992441,0.074281976],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p113 := [[707.61456,-250,569.874],[0.86343795,-0.042948812,0.49705553,0.07460662],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p114 := [[714.14746,-250,558.8558],[0.8646707,-0.042885087,0.49486414,0.07493265],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p115 := [[720.73663,-250,547.8711],[0.8658975,-0.042820744,0.4926701,0.07526005],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p116 := [[727.382,-250,536.92035],[0.8671182,-0.04275579,0.49047363,0.075588815],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p117 := [[734.0833,-250,526.0037],[0.86833256,-0.042690232,0.4882749,0.07591895],[1,0,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p118 := [[740.84045,-250,515.1216],[0.8695407,-0.042624075,0.4860741,0.07625045],[1,0,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget p119 := [[747.6531,-250,504.2741],[0.8707424,-0.042557333,0.4838714,0.07658331],[1,0,-2,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p120 := [[754.5211,-250,493.4616],[0.8719376,-0.04249001,0.48166704,0.07691753],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    ! not reachable as programmed: no configuration of branch cfx=6 within the axis ranges
    CONST robtarget p121 := [[761.44434,-250,482.68433],[0.8731262,-0.042422116,0.47946113,0.0772531],[0,0,0,6],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];

    PROC main()
        MoveJ p001, v500, fine, tSprayGun;
        MoveL p002, vPath, z1, tSprayGun;
        MoveL p003, vPath, z1, tSprayGun;
        MoveL p004, vPath, z1, tSprayGun;
        MoveL p005, vPath, z1, tSprayGun;
        MoveL p006, vPath, z1, tSprayGun;
        MoveL p007, vPath, z1, tSprayGun;
        MoveL p008, vPath, z1, tSprayGun;
        MoveL p009, vPath, z1, tSprayGun;
        MoveL p010, vPath, z1, tSprayGun;
        MoveL p011, vPath, z1, tSprayGun;
        MoveL p012, vPath, z1, tSprayGun;
        MoveL p013, vPath, z1, tSprayGun;
        MoveL p014, vPath, z1, tSprayGun;
        MoveL p015, vPath, z1, tSprayGun;
        MoveL p016, vPath, z1, tSprayGun;
        MoveL p017, vPath, z1, tSprayGun;
        MoveL p018, vPath, z1, tSprayGun;
        MoveL p019, vPath, z1, tSprayGun;
        MoveL p020, vPath, z1, tSprayGun;
        MoveL p021, vPath, z1, tSprayGun;
        MoveL p022, vPath, z1, tSprayGun;
        MoveL p023, vPath, z1, tSprayGun;
        MoveL p024, vPath, z1, tSprayGun;
        MoveL p025, vPath, z1, tSprayGun;
        MoveL p026, vPath, z1, tSprayGun;
        MoveL p027, vPath, z1, tSprayGun;
        MoveL p028, vPath, z1, tSprayGun;
        MoveL p029, vPath, z1, tSprayGun;
        MoveL p030, vPath, z1, tSprayGun;
        MoveL p031, vPath, z1, tSprayGun;
        MoveL p032, vPath, z1, tSprayGun;
        MoveL p033, vPath, z1, tSprayGun;
        MoveL p034, vPath, z1, tSprayGun;
        MoveL p035, vPath, z1, tSprayGun;
        MoveL p036, vPath, z1, tSprayGun;
        MoveL p037, vPath, z1, tSprayGun;
        MoveL p038, vPath, z1, tSprayGun;
        MoveL p039, vPath, z1, tSprayGun;
        MoveL p040, vPath, z1, tSprayGun;
        MoveL p041, vPath, z1, tSprayGun;
        MoveL p042, vPath, z1, tSprayGun;
        MoveL p043, vPath, z1, tSprayGun;
        MoveL p044, vPath, z1, tSprayGun;
        MoveL p045, vPath, z1, tSprayGun;
        MoveL p046, vPath, z1, tSprayGun;
        MoveL p047, vPath, z1, tSprayGun;
        MoveL p048, vPath, z1, tSprayGun;
        MoveL p049, vPath, z1, tSprayGun;
        MoveL p050, vPath, z1, tSprayGun;
        MoveL p051, vPath, z1, tSprayGun;
        MoveL p052, vPath, z1, tSprayGun;
        MoveL p053, vPath, z1, tSprayGun;
        MoveL p054, vPath, z1, tSprayGun;
        MoveL p055, vPath, z1, tSprayGun;
        MoveL p056, vPath, z1, tSprayGun;
        MoveL p057, vPath, z1, tSprayGun;
        MoveL p058, vPath, z1, tSprayGun;
        MoveL p059, vPath, z1, tSprayGun;
        MoveL p060, vPath, z1, tSprayGun;
        MoveL p061, vPath, z1, tSprayGun;
        MoveL p062, vPath, z1, tSprayGun;
        MoveL p063, vPath, z1, tSprayGun;
        MoveL p064, vPath, z1, tSprayGun;
        MoveL p065, vPath, z1, tSprayGun;
        MoveL p066, vPath, z1, tSprayGun;
        MoveL p067, vPath, z1, tSprayGun;
        MoveL p068, vPath, z1, tSprayGun;
        MoveL p069, vPath, z1, tSprayGun;
        MoveL p070, vPath, z1, tSprayGun;
        MoveL p071, vPath, z1, tSprayGun;
        MoveL p072, vPath, z1, tSprayGun;
        MoveL p073, vPath, z1, tSprayGun;
        MoveL p074, vPath, z1, tSprayGun;
        MoveL p075, vPath, z1, tSprayGun;
        MoveL p076, vPath, z1, tSprayGun;
        MoveL p077, vPath, z1, tSprayGun;
        MoveL p078, vPath, z1, tSprayGun;
        MoveL p079, vPath, z1, tSprayGun;
        MoveL p080, vPath, z1, tSprayGun;
        MoveL p081, vPath, z1, tSprayGun;
        MoveL p082, vPath, z1, tSprayGun;
        MoveL p083, vPath, z1, tSprayGun;
        MoveL p084, vPath, z1, tSprayGun;
        MoveL p085, vPath, z1, tSprayGun;
        MoveL p086, vPath, z1, tSprayGun;
        MoveL p087, vPath, z1, tSprayGun;
        MoveL p088, vPath, z1, tSprayGun;
        MoveL p089, vPath, z1, tSprayGun;
        MoveL p090, vPath, z1, tSprayGun;
        MoveL p091, vPath, z1, tSprayGun;
        MoveL p092, vPath, z1, tSprayGun;
        MoveL p093, vPath, z1, tSprayGun;
        MoveL p094, vPath, z1, tSprayGun;
        MoveL p095, vPath, z1, tSprayGun;
        MoveL p096, vPath, z1, tSprayGun;
        MoveL p097, vPath, z1, tSprayGun;
        MoveL p098, vPath, z1, tSprayGun;
        MoveL p099, vPath, z1, tSprayGun;
        MoveL p100, vPath, z1, tSprayGun;
        MoveL p101, vPath, z1, tSprayGun;
        MoveL p102, vPath, z1, tSprayGun;
        MoveL p103, vPath, z1, tSprayGun;
        MoveL p104, vPath, z1, tSprayGun;
        MoveL p105, vPath, z1, tSprayGun;
        MoveL p106, vPath, z1, tSprayGun;
        MoveL p107, vPath, z1, tSprayGun;
        MoveL p108, vPath, z1, tSprayGun;
        MoveL p109, vPath, z1, tSprayGun;
        MoveL p110, vPath, z1, tSprayGun;
        MoveL p111, vPath, z1, tSprayGun;
        MoveL p112, vPath, z1, tSprayGun;
        MoveL p113, vPath, z1, tSprayGun;
        MoveL p114, vPath, z1, tSprayGun;
        MoveL p115, vPath, z1, tSprayGun;
        MoveL p116, vPath, z1, tSprayGun;
        MoveL p117, vPath, z1, tSprayGun;
        MoveL p118, vPath, z1, tSprayGun;
        MoveL p119, vPath, z1, tSprayGun;
        MoveL p120, vPath, z1, tSprayGun;
        MoveL p121, vPath, fine, tSprayGun;
    ENDPROC
ENDMODULE
