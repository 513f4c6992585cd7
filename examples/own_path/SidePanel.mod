MODULE SidePanel
    !***********************************************************
    ! Side panel, three rows, taught in RobotStudio.
    ! Gun tMyGun: 45 deg head, 212 mm standoff; doSpray opens it.
    ! Targets are in wobjPanel (x along the rows, y up the panel,
    ! z out of the panel towards the robot).
    !***********************************************************
    PERS tooldata tMyGun:=[TRUE,[[150,0,250],[0.92388,0,0.382683,0]],[2,[40,0,90],[1,0,0,0],0,0,0]];
    TASK PERS wobjdata wobjPanel:=[FALSE,TRUE,"",[[600,300,600],[0.469846,0.32899,0.469846,0.67101]],[[0,0,0],[1,0,0,0]]];
    CONST speeddata vPaint:=[200,500,5000,1000];
    CONST jointtarget jHome:=[[0,0,0,0,30,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];

    CONST robtarget pRow1_01:=[[-150,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_02:=[[-130,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_03:=[[-110,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_04:=[[-90,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_05:=[[-70,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_06:=[[-50,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_07:=[[-30,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_08:=[[-10,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_09:=[[10,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_10:=[[30,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_11:=[[50,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_12:=[[70,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_13:=[[90,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_14:=[[110,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_15:=[[130,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow1_16:=[[150,100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_01:=[[150,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_02:=[[130,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_03:=[[110,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_04:=[[90,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_05:=[[70,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_06:=[[50,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_07:=[[30,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_08:=[[10,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_09:=[[-10,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_10:=[[-30,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_11:=[[-50,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_12:=[[-70,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_13:=[[-90,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_14:=[[-110,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_15:=[[-130,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow2_16:=[[-150,0,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_01:=[[-150,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_02:=[[-130,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_03:=[[-110,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_04:=[[-90,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_05:=[[-70,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_06:=[[-50,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_07:=[[-30,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_08:=[[-10,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_09:=[[10,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_10:=[[30,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_11:=[[50,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_12:=[[70,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_13:=[[90,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_14:=[[110,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_15:=[[130,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pRow3_16:=[[150,-100,0],[1,0,0,0],[0,-2,-2,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];

    PROC main()
        ConfJ\On;
        ConfL\On;
        MoveAbsJ jHome,v1000,z50,tMyGun;
        ! Approach 100 mm off the panel, then to the first target of row 1.
        MoveJ Offs(pRow1_01,0,0,100),v1000,z20,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_01,v500,fine,tMyGun\WObj:=wobjPanel;
        WaitTime 0.2;
        SetDO doSpray,1;
        PaintRow1;
        PaintRow2;
        PaintRow3;
        SetDO doSpray,0;
        ! Retract and home.
        MoveL Offs(pRow3_16,0,0,100),v500,z20,tMyGun\WObj:=wobjPanel;
        MoveAbsJ jHome,v1000,fine,tMyGun;
    ENDPROC

    PROC PaintRow1()
        MoveL pRow1_02,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_03,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_04,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_05,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_06,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_07,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_08,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_09,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_10,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_11,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_12,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_13,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_14,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_15,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow1_16,vPaint,z5,tMyGun\WObj:=wobjPanel;
    ENDPROC

    PROC PaintRow2()
        MoveL pRow2_01,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_02,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_03,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_04,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_05,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_06,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_07,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_08,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_09,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_10,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_11,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_12,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_13,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_14,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_15,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow2_16,vPaint,z5,tMyGun\WObj:=wobjPanel;
    ENDPROC

    PROC PaintRow3()
        MoveL pRow3_01,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_02,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_03,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_04,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_05,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_06,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_07,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_08,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_09,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_10,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_11,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_12,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_13,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_14,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_15,vPaint,z5,tMyGun\WObj:=wobjPanel;
        MoveL pRow3_16,vPaint,fine,tMyGun\WObj:=wobjPanel;
    ENDPROC
ENDMODULE
