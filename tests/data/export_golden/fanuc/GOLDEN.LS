/PROG  GOLDEN
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "PROPS";
PROG_SIZE	= 0;
CREATE		= DATE 26-01-01  TIME 00:00:00;
MODIFIED	= DATE 26-01-01  TIME 00:00:00;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 29;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:  ! validated ;
   2:  ! PROPS twin test program ;
   3:  PR[91]=LPOS ;
   4:  PR[91,1]=0.000000 ;
   5:  PR[91,2]=0.000000 ;
   6:  PR[91,3]=200.000000 ;
   7:  PR[91,4]=0.00000000 ;
   8:  PR[91,5]=0.00000000 ;
   9:  PR[91,6]=0.00000000 ;
  10:  UTOOL[1]=PR[91] ;
  11:  PR[91]=LPOS ;
  12:  PR[91,1]=1200.000000 ;
  13:  PR[91,2]=0.000000 ;
  14:  PR[91,3]=400.000000 ;
  15:  PR[91,4]=0.00000000 ;
  16:  PR[91,5]=0.00000000 ;
  17:  PR[91,6]=85.94366927 ;
  18:  UFRAME[1]=PR[91] ;
  19:  UTOOL_NUM=1 ;
  20:  UFRAME_NUM=1 ;
  21:J P[1] 10% FINE ;
  22:  DO[1]=ON ;
  23:  ! face 2, path 0, pass 0 ;
  24:L P[2] 60mm/sec FINE ;
  25:L P[3] 60mm/sec CNT100 ;
  26:L P[4] 60mm/sec FINE ;
  27:L P[5] 60mm/sec FINE ;
  28:  DO[1]=OFF ;
  29:J P[6] 2% FINE ;
/POS
P[1]{
   GP1:
	UF : 1, UT : 1,
	J1= 5.72957795 deg,	J2= 11.45915590 deg,	J3= -17.18873385 deg,
	J4= 22.91831181 deg,	J5= 45.83662361 deg,	J6= -34.37746771 deg
};
P[2]{
   GP1:
	UF : 1, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X = 257.751497  mm,	Y = -152.345015  mm,	Z = 1129.269112  mm,
	W = -175.03517529 deg,	P = 52.45968868 deg,	R = 127.91418695 deg
};
P[3]{
   GP1:
	UF : 1, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X = 275.309459  mm,	Y = -156.903305  mm,	Z = 1105.378272  mm,
	W = -177.77250323 deg,	P = 51.24701336 deg,	R = 126.25150337 deg
};
P[4]{
   GP1:
	UF : 1, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X = 292.913691  mm,	Y = -160.740392  mm,	Z = 1081.499306  mm,
	W = 179.64437544 deg,	P = 49.96597818 deg,	R = 124.72899921 deg
};
P[5]{
   GP1:
	UF : 1, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X = 310.546297  mm,	Y = -163.861196  mm,	Z = 1057.644147  mm,
	W = 177.20924975 deg,	P = 48.62244581 deg,	R = 123.34075768 deg
};
P[6]{
   GP1:
	UF : 1, UT : 1,
	J1= 8.59436693 deg,	J2= 14.32394488 deg,	J3= -14.32394488 deg,
	J4= 25.78310078 deg,	J5= 48.70141259 deg,	J6= -31.51267873 deg
};
/END
