<?xml version="1.0"?>
<!-- A chain of 300 fixed joints, deeper than the loader's limit of 256. -->
<robot name="long_chain">
  <link name="base_link">
    <inertial>
      <mass value="1.4"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="l0"/>
  <joint name="j0" type="fixed"><parent link="base_link"/><child link="l0"/></joint>
  <link name="l1"/>
  <joint name="j1" type="fixed"><parent link="l0"/><child link="l1"/></joint>
  <link name="l2"/>
  <joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/></joint>
  <link name="l3"/>
  <joint name="j3" type="fixed"><parent link="l2"/><child link="l3"/></joint>
  <link name="l4"/>
  <joint name="j4" type="fixed"><parent link="l3"/><child link="l4"/></joint>
  <link name="l5"/>
  <joint name="j5" type="fixed"><parent link="l4"/><child link="l5"/></joint>
  <link name="l6"/>
  <joint name="j6" type="fixed"><parent link="l5"/><child link="l6"/></joint>
  <link name="l7"/>
  <joint name="j7" type="fixed"><parent link="l6"/><child link="l7"/></joint>
  <link name="l8"/>
  <joint name="j8" type="fixed"><parent link="l7"/><child link="l8"/></joint>
  <link name="l9"/>
  <joint name="j9" type="fixed"><parent link="l8"/><child link="l9"/></joint>
  <link name="l10"/>
  <joint name="j10" type="fixed"><parent link="l9"/><child link="l10"/></joint>
  <link name="l11"/>
  <joint name="j11" type="fixed"><parent link="l10"/><child link="l11"/></joint>
  <link name="l12"/>
  <joint name="j12" type="fixed"><parent link="l11"/><child link="l12"/></joint>
  <link name="l13"/>
  <joint name="j13" type="fixed"><parent link="l12"/><child link="l13"/></joint>
  <link name="l14"/>
  <joint name="j14" type="fixed"><parent link="l13"/><child link="l14"/></joint>
  <link name="l15"/>
  <joint name="j15" type="fixed"><parent link="l14"/><child link="l15"/></joint>
  <link name="l16"/>
  <joint name="j16" type="fixed"><parent link="l15"/><child link="l16"/></joint>
  <link name="l17"/>
  <joint name="j17" type="fixed"><parent link="l16"/><child link="l17"/></joint>
  <link name="l18"/>
  <joint name="j18" type="fixed"><parent link="l17"/><child link="l18"/></joint>
  <link name="l19"/>
  <joint name="j19" type="fixed"><parent link="l18"/><child link="l19"/></joint>
  <link name="l20"/>
  <joint name="j20" type="fixed"><parent link="l19"/><child link="l20"/></joint>
  <link name="l21"/>
  <joint name="j21" type="fixed"><parent link="l20"/><child link="l21"/></joint>
  <link name="l22"/>
  <joint name="j22" type="fixed"><parent link="l21"/><child link="l22"/></joint>
  <link name="l23"/>
  <joint name="j23" type="fixed"><parent link="l22"/><child link="l23"/></joint>
  <link name="l24"/>
  <joint name="j24" type="fixed"><parent link="l23"/><child link="l24"/></joint>
  <link name="l25"/>
  <joint name="j25" type="fixed"><parent link="l24"/><child link="l25"/></joint>
  <link name="l26"/>
  <joint name="j26" type="fixed"><parent link="l25"/><child link="l26"/></joint>
  <link name="l27"/>
  <joint name="j27" type="fixed"><parent link="l26"/><child link="l27"/></joint>
  <link name="l28"/>
  <joint name="j28" type="fixed"><parent link="l27"/><child link="l28"/></joint>
  <link name="l29"/>
  <joint name="j29" type="fixed"><parent link="l28"/><child link="l29"/></joint>
  <link name="l30"/>
  <joint name="j30" type="fixed"><parent link="l29"/><child link="l30"/></joint>
  <link name="l31"/>
  <joint name="j31" type="fixed"><parent link="l30"/><child link="l31"/></joint>
  <link name="l32"/>
  <joint name="j32" type="fixed"><parent link="l31"/><child link="l32"/></joint>
  <link name="l33"/>
  <joint name="j33" type="fixed"><parent link="l32"/><child link="l33"/></joint>
  <link name="l34"/>
  <joint name="j34" type="fixed"><parent link="l33"/><child link="l34"/></joint>
  <link name="l35"/>
  <joint name="j35" type="fixed"><parent link="l34"/><child link="l35"/></joint>
  <link name="l36"/>
  <joint name="j36" type="fixed"><parent link="l35"/><child link="l36"/></joint>
  <link name="l37"/>
  <joint name="j37" type="fixed"><parent link="l36"/><child link="l37"/></joint>
  <link name="l38"/>
  <joint name="j38" type="fixed"><parent link="l37"/><child link="l38"/></joint>
  <link name="l39"/>
  <joint name="j39" type="fixed"><parent link="l38"/><child link="l39"/></joint>
  <link name="l40"/>
  <joint name="j40" type="fixed"><parent link="l39"/><child link="l40"/></joint>
  <link name="l41"/>
  <joint name="j41" type="fixed"><parent link="l40"/><child link="l41"/></joint>
  <link name="l42"/>
  <joint name="j42" type="fixed"><parent link="l41"/><child link="l42"/></joint>
  <link name="l43"/>
  <joint name="j43" type="fixed"><parent link="l42"/><child link="l43"/></joint>
  <link name="l44"/>
  <joint name="j44" type="fixed"><parent link="l43"/><child link="l44"/></joint>
  <link name="l45"/>
  <joint name="j45" type="fixed"><parent link="l44"/><child link="l45"/></joint>
  <link name="l46"/>
  <joint name="j46" type="fixed"><parent link="l45"/><child link="l46"/></joint>
  <link name="l47"/>
  <joint name="j47" type="fixed"><parent link="l46"/><child link="l47"/></joint>
  <link name="l48"/>
  <joint name="j48" type="fixed"><parent link="l47"/><child link="l48"/></joint>
  <link name="l49"/>
  <joint name="j49" type="fixed"><parent link="l48"/><child link="l49"/></joint>
  <link name="l50"/>
  <joint name="j50" type="fixed"><parent link="l49"/><child link="l50"/></joint>
  <link name="l51"/>
  <joint name="j51" type="fixed"><parent link="l50"/><child link="l51"/></joint>
  <link name="l52"/>
  <joint name="j52" type="fixed"><parent link="l51"/><child link="l52"/></joint>
  <link name="l53"/>
  <joint name="j53" type="fixed"><parent link="l52"/><child link="l53"/></joint>
  <link name="l54"/>
  <joint name="j54" type="fixed"><parent link="l53"/><child link="l54"/></joint>
  <link name="l55"/>
  <joint name="j55" type="fixed"><parent link="l54"/><child link="l55"/></joint>
  <link name="l56"/>
  <joint name="j56" type="fixed"><parent link="l55"/><child link="l56"/></joint>
  <link name="l57"/>
  <joint name="j57" type="fixed"><parent link="l56"/><child link="l57"/></joint>
  <link name="l58"/>
  <joint name="j58" type="fixed"><parent link="l57"/><child link="l58"/></joint>
  <link name="l59"/>
  <joint name="j59" type="fixed"><parent link="l58"/><child link="l59"/></joint>
  <link name="l60"/>
  <joint name="j60" type="fixed"><parent link="l59"/><child link="l60"/></joint>
  <link name="l61"/>
  <joint name="j61" type="fixed"><parent link="l60"/><child link="l61"/></joint>
  <link name="l62"/>
  <joint name="j62" type="fixed"><parent link="l61"/><child link="l62"/></joint>
  <link name="l63"/>
  <joint name="j63" type="fixed"><parent link="l62"/><child link="l63"/></joint>
  <link name="l64"/>
  <joint name="j64" type="fixed"><parent link="l63"/><child link="l64"/></joint>
  <link name="l65"/>
  <joint name="j65" type="fixed"><parent link="l64"/><child link="l65"/></joint>
  <link name="l66"/>
  <joint name="j66" type="fixed"><parent link="l65"/><child link="l66"/></joint>
  <link name="l67"/>
  <joint name="j67" type="fixed"><parent link="l66"/><child link="l67"/></joint>
  <link name="l68"/>
  <joint name="j68" type="fixed"><parent link="l67"/><child link="l68"/></joint>
  <link name="l69"/>
  <joint name="j69" type="fixed"><parent link="l68"/><child link="l69"/></joint>
  <link name="l70"/>
  <joint name="j70" type="fixed"><parent link="l69"/><child link="l70"/></joint>
  <link name="l71"/>
  <joint name="j71" type="fixed"><parent link="l70"/><child link="l71"/></joint>
  <link name="l72"/>
  <joint name="j72" type="fixed"><parent link="l71"/><child link="l72"/></joint>
  <link name="l73"/>
  <joint name="j73" type="fixed"><parent link="l72"/><child link="l73"/></joint>
  <link name="l74"/>
  <joint name="j74" type="fixed"><parent link="l73"/><child link="l74"/></joint>
  <link name="l75"/>
  <joint name="j75" type="fixed"><parent link="l74"/><child link="l75"/></joint>
  <link name="l76"/>
  <joint name="j76" type="fixed"><parent link="l75"/><child link="l76"/></joint>
  <link name="l77"/>
  <joint name="j77" type="fixed"><parent link="l76"/><child link="l77"/></joint>
  <link name="l78"/>
  <joint name="j78" type="fixed"><parent link="l77"/><child link="l78"/></joint>
  <link name="l79"/>
  <joint name="j79" type="fixed"><parent link="l78"/><child link="l79"/></joint>
  <link name="l80"/>
  <joint name="j80" type="fixed"><parent link="l79"/><child link="l80"/></joint>
  <link name="l81"/>
  <joint name="j81" type="fixed"><parent link="l80"/><child link="l81"/></joint>
  <link name="l82"/>
  <joint name="j82" type="fixed"><parent link="l81"/><child link="l82"/></joint>
  <link name="l83"/>
  <joint name="j83" type="fixed"><parent link="l82"/><child link="l83"/></joint>
  <link name="l84"/>
  <joint name="j84" type="fixed"><parent link="l83"/><child link="l84"/></joint>
  <link name="l85"/>
  <joint name="j85" type="fixed"><parent link="l84"/><child link="l85"/></joint>
  <link name="l86"/>
  <joint name="j86" type="fixed"><parent link="l85"/><child link="l86"/></joint>
  <link name="l87"/>
  <joint name="j87" type="fixed"><parent link="l86"/><child link="l87"/></joint>
  <link name="l88"/>
  <joint name="j88" type="fixed"><parent link="l87"/><child link="l88"/></joint>
  <link name="l89"/>
  <joint name="j89" type="fixed"><parent link="l88"/><child link="l89"/></joint>
  <link name="l90"/>
  <joint name="j90" type="fixed"><parent link="l89"/><child link="l90"/></joint>
  <link name="l91"/>
  <joint name="j91" type="fixed"><parent link="l90"/><child link="l91"/></joint>
  <link name="l92"/>
  <joint name="j92" type="fixed"><parent link="l91"/><child link="l92"/></joint>
  <link name="l93"/>
  <joint name="j93" type="fixed"><parent link="l92"/><child link="l93"/></joint>
  <link name="l94"/>
  <joint name="j94" type="fixed"><parent link="l93"/><child link="l94"/></joint>
  <link name="l95"/>
  <joint name="j95" type="fixed"><parent link="l94"/><child link="l95"/></joint>
  <link name="l96"/>
  <joint name="j96" type="fixed"><parent link="l95"/><child link="l96"/></joint>
  <link name="l97"/>
  <joint name="j97" type="fixed"><parent link="l96"/><child link="l97"/></joint>
  <link name="l98"/>
  <joint name="j98" type="fixed"><parent link="l97"/><child link="l98"/></joint>
  <link name="l99"/>
  <joint name="j99" type="fixed"><parent link="l98"/><child link="l99"/></joint>
  <link name="l100"/>
  <joint name="j100" type="fixed"><parent link="l99"/><child link="l100"/></joint>
  <link name="l101"/>
  <joint name="j101" type="fixed"><parent link="l100"/><child link="l101"/></joint>
  <link name="l102"/>
  <joint name="j102" type="fixed"><parent link="l101"/><child link="l102"/></joint>
  <link name="l103"/>
  <joint name="j103" type="fixed"><parent link="l102"/><child link="l103"/></joint>
  <link name="l104"/>
  <joint name="j104" type="fixed"><parent link="l103"/><child link="l104"/></joint>
  <link name="l105"/>
  <joint name="j105" type="fixed"><parent link="l104"/><child link="l105"/></joint>
  <link name="l106"/>
  <joint name="j106" type="fixed"><parent link="l105"/><child link="l106"/></joint>
  <link name="l107"/>
  <joint name="j107" type="fixed"><parent link="l106"/><child link="l107"/></joint>
  <link name="l108"/>
  <joint name="j108" type="fixed"><parent link="l107"/><child link="l108"/></joint>
  <link name="l109"/>
  <joint name="j109" type="fixed"><parent link="l108"/><child link="l109"/></joint>
  <link name="l110"/>
  <joint name="j110" type="fixed"><parent link="l109"/><child link="l110"/></joint>
  <link name="l111"/>
  <joint name="j111" type="fixed"><parent link="l110"/><child link="l111"/></joint>
  <link name="l112"/>
  <joint name="j112" type="fixed"><parent link="l111"/><child link="l112"/></joint>
  <link name="l113"/>
  <joint name="j113" type="fixed"><parent link="l112"/><child link="l113"/></joint>
  <link name="l114"/>
  <joint name="j114" type="fixed"><parent link="l113"/><child link="l114"/></joint>
  <link name="l115"/>
  <joint name="j115" type="fixed"><parent link="l114"/><child link="l115"/></joint>
  <link name="l116"/>
  <joint name="j116" type="fixed"><parent link="l115"/><child link="l116"/></joint>
  <link name="l117"/>
  <joint name="j117" type="fixed"><parent link="l116"/><child link="l117"/></joint>
  <link name="l118"/>
  <joint name="j118" type="fixed"><parent link="l117"/><child link="l118"/></joint>
  <link name="l119"/>
  <joint name="j119" type="fixed"><parent link="l118"/><child link="l119"/></joint>
  <link name="l120"/>
  <joint name="j120" type="fixed"><parent link="l119"/><child link="l120"/></joint>
  <link name="l121"/>
  <joint name="j121" type="fixed"><parent link="l120"/><child link="l121"/></joint>
  <link name="l122"/>
  <joint name="j122" type="fixed"><parent link="l121"/><child link="l122"/></joint>
  <link name="l123"/>
  <joint name="j123" type="fixed"><parent link="l122"/><child link="l123"/></joint>
  <link name="l124"/>
  <joint name="j124" type="fixed"><parent link="l123"/><child link="l124"/></joint>
  <link name="l125"/>
  <joint name="j125" type="fixed"><parent link="l124"/><child link="l125"/></joint>
  <link name="l126"/>
  <joint name="j126" type="fixed"><parent link="l125"/><child link="l126"/></joint>
  <link name="l127"/>
  <joint name="j127" type="fixed"><parent link="l126"/><child link="l127"/></joint>
  <link name="l128"/>
  <joint name="j128" type="fixed"><parent link="l127"/><child link="l128"/></joint>
  <link name="l129"/>
  <joint name="j129" type="fixed"><parent link="l128"/><child link="l129"/></joint>
  <link name="l130"/>
  <joint name="j130" type="fixed"><parent link="l129"/><child link="l130"/></joint>
  <link name="l131"/>
  <joint name="j131" type="fixed"><parent link="l130"/><child link="l131"/></joint>
  <link name="l132"/>
  <joint name="j132" type="fixed"><parent link="l131"/><child link="l132"/></joint>
  <link name="l133"/>
  <joint name="j133" type="fixed"><parent link="l132"/><child link="l133"/></joint>
  <link name="l134"/>
  <joint name="j134" type="fixed"><parent link="l133"/><child link="l134"/></joint>
  <link name="l135"/>
  <joint name="j135" type="fixed"><parent link="l134"/><child link="l135"/></joint>
  <link name="l136"/>
  <joint name="j136" type="fixed"><parent link="l135"/><child link="l136"/></joint>
  <link name="l137"/>
  <joint name="j137" type="fixed"><parent link="l136"/><child link="l137"/></joint>
  <link name="l138"/>
  <joint name="j138" type="fixed"><parent link="l137"/><child link="l138"/></joint>
  <link name="l139"/>
  <joint name="j139" type="fixed"><parent link="l138"/><child link="l139"/></joint>
  <link name="l140"/>
  <joint name="j140" type="fixed"><parent link="l139"/><child link="l140"/></joint>
  <link name="l141"/>
  <joint name="j141" type="fixed"><parent link="l140"/><child link="l141"/></joint>
  <link name="l142"/>
  <joint name="j142" type="fixed"><parent link="l141"/><child link="l142"/></joint>
  <link name="l143"/>
  <joint name="j143" type="fixed"><parent link="l142"/><child link="l143"/></joint>
  <link name="l144"/>
  <joint name="j144" type="fixed"><parent link="l143"/><child link="l144"/></joint>
  <link name="l145"/>
  <joint name="j145" type="fixed"><parent link="l144"/><child link="l145"/></joint>
  <link name="l146"/>
  <joint name="j146" type="fixed"><parent link="l145"/><child link="l146"/></joint>
  <link name="l147"/>
  <joint name="j147" type="fixed"><parent link="l146"/><child link="l147"/></joint>
  <link name="l148"/>
  <joint name="j148" type="fixed"><parent link="l147"/><child link="l148"/></joint>
  <link name="l149"/>
  <joint name="j149" type="fixed"><parent link="l148"/><child link="l149"/></joint>
  <link name="l150"/>
  <joint name="j150" type="fixed"><parent link="l149"/><child link="l150"/></joint>
  <link name="l151"/>
  <joint name="j151" type="fixed"><parent link="l150"/><child link="l151"/></joint>
  <link name="l152"/>
  <joint name="j152" type="fixed"><parent link="l151"/><child link="l152"/></joint>
  <link name="l153"/>
  <joint name="j153" type="fixed"><parent link="l152"/><child link="l153"/></joint>
  <link name="l154"/>
  <joint name="j154" type="fixed"><parent link="l153"/><child link="l154"/></joint>
  <link name="l155"/>
  <joint name="j155" type="fixed"><parent link="l154"/><child link="l155"/></joint>
  <link name="l156"/>
  <joint name="j156" type="fixed"><parent link="l155"/><child link="l156"/></joint>
  <link name="l157"/>
  <joint name="j157" type="fixed"><parent link="l156"/><child link="l157"/></joint>
  <link name="l158"/>
  <joint name="j158" type="fixed"><parent link="l157"/><child link="l158"/></joint>
  <link name="l159"/>
  <joint name="j159" type="fixed"><parent link="l158"/><child link="l159"/></joint>
  <link name="l160"/>
  <joint name="j160" type="fixed"><parent link="l159"/><child link="l160"/></joint>
  <link name="l161"/>
  <joint name="j161" type="fixed"><parent link="l160"/><child link="l161"/></joint>
  <link name="l162"/>
  <joint name="j162" type="fixed"><parent link="l161"/><child link="l162"/></joint>
  <link name="l163"/>
  <joint name="j163" type="fixed"><parent link="l162"/><child link="l163"/></joint>
  <link name="l164"/>
  <joint name="j164" type="fixed"><parent link="l163"/><child link="l164"/></joint>
  <link name="l165"/>
  <joint name="j165" type="fixed"><parent link="l164"/><child link="l165"/></joint>
  <link name="l166"/>
  <joint name="j166" type="fixed"><parent link="l165"/><child link="l166"/></joint>
  <link name="l167"/>
  <joint name="j167" type="fixed"><parent link="l166"/><child link="l167"/></joint>
  <link name="l168"/>
  <joint name="j168" type="fixed"><parent link="l167"/><child link="l168"/></joint>
  <link name="l169"/>
  <joint name="j169" type="fixed"><parent link="l168"/><child link="l169"/></joint>
  <link name="l170"/>
  <joint name="j170" type="fixed"><parent link="l169"/><child link="l170"/></joint>
  <link name="l171"/>
  <joint name="j171" type="fixed"><parent link="l170"/><child link="l171"/></joint>
  <link name="l172"/>
  <joint name="j172" type="fixed"><parent link="l171"/><child link="l172"/></joint>
  <link name="l173"/>
  <joint name="j173" type="fixed"><parent link="l172"/><child link="l173"/></joint>
  <link name="l174"/>
  <joint name="j174" type="fixed"><parent link="l173"/><child link="l174"/></joint>
  <link name="l175"/>
  <joint name="j175" type="fixed"><parent link="l174"/><child link="l175"/></joint>
  <link name="l176"/>
  <joint name="j176" type="fixed"><parent link="l175"/><child link="l176"/></joint>
  <link name="l177"/>
  <joint name="j177" type="fixed"><parent link="l176"/><child link="l177"/></joint>
  <link name="l178"/>
  <joint name="j178" type="fixed"><parent link="l177"/><child link="l178"/></joint>
  <link name="l179"/>
  <joint name="j179" type="fixed"><parent link="l178"/><child link="l179"/></joint>
  <link name="l180"/>
  <joint name="j180" type="fixed"><parent link="l179"/><child link="l180"/></joint>
  <link name="l181"/>
  <joint name="j181" type="fixed"><parent link="l180"/><child link="l181"/></joint>
  <link name="l182"/>
  <joint name="j182" type="fixed"><parent link="l181"/><child link="l182"/></joint>
  <link name="l183"/>
  <joint name="j183" type="fixed"><parent link="l182"/><child link="l183"/></joint>
  <link name="l184"/>
  <joint name="j184" type="fixed"><parent link="l183"/><child link="l184"/></joint>
  <link name="l185"/>
  <joint name="j185" type="fixed"><parent link="l184"/><child link="l185"/></joint>
  <link name="l186"/>
  <joint name="j186" type="fixed"><parent link="l185"/><child link="l186"/></joint>
  <link name="l187"/>
  <joint name="j187" type="fixed"><parent link="l186"/><child link="l187"/></joint>
  <link name="l188"/>
  <joint name="j188" type="fixed"><parent link="l187"/><child link="l188"/></joint>
  <link name="l189"/>
  <joint name="j189" type="fixed"><parent link="l188"/><child link="l189"/></joint>
  <link name="l190"/>
  <joint name="j190" type="fixed"><parent link="l189"/><child link="l190"/></joint>
  <link name="l191"/>
  <joint name="j191" type="fixed"><parent link="l190"/><child link="l191"/></joint>
  <link name="l192"/>
  <joint name="j192" type="fixed"><parent link="l191"/><child link="l192"/></joint>
  <link name="l193"/>
  <joint name="j193" type="fixed"><parent link="l192"/><child link="l193"/></joint>
  <link name="l194"/>
  <joint name="j194" type="fixed"><parent link="l193"/><child link="l194"/></joint>
  <link name="l195"/>
  <joint name="j195" type="fixed"><parent link="l194"/><child link="l195"/></joint>
  <link name="l196"/>
  <joint name="j196" type="fixed"><parent link="l195"/><child link="l196"/></joint>
  <link name="l197"/>
  <joint name="j197" type="fixed"><parent link="l196"/><child link="l197"/></joint>
  <link name="l198"/>
  <joint name="j198" type="fixed"><parent link="l197"/><child link="l198"/></joint>
  <link name="l199"/>
  <joint name="j199" type="fixed"><parent link="l198"/><child link="l199"/></joint>
  <link name="l200"/>
  <joint name="j200" type="fixed"><parent link="l199"/><child link="l200"/></joint>
  <link name="l201"/>
  <joint name="j201" type="fixed"><parent link="l200"/><child link="l201"/></joint>
  <link name="l202"/>
  <joint name="j202" type="fixed"><parent link="l201"/><child link="l202"/></joint>
  <link name="l203"/>
  <joint name="j203" type="fixed"><parent link="l202"/><child link="l203"/></joint>
  <link name="l204"/>
  <joint name="j204" type="fixed"><parent link="l203"/><child link="l204"/></joint>
  <link name="l205"/>
  <joint name="j205" type="fixed"><parent link="l204"/><child link="l205"/></joint>
  <link name="l206"/>
  <joint name="j206" type="fixed"><parent link="l205"/><child link="l206"/></joint>
  <link name="l207"/>
  <joint name="j207" type="fixed"><parent link="l206"/><child link="l207"/></joint>
  <link name="l208"/>
  <joint name="j208" type="fixed"><parent link="l207"/><child link="l208"/></joint>
  <link name="l209"/>
  <joint name="j209" type="fixed"><parent link="l208"/><child link="l209"/></joint>
  <link name="l210"/>
  <joint name="j210" type="fixed"><parent link="l209"/><child link="l210"/></joint>
  <link name="l211"/>
  <joint name="j211" type="fixed"><parent link="l210"/><child link="l211"/></joint>
  <link name="l212"/>
  <joint name="j212" type="fixed"><parent link="l211"/><child link="l212"/></joint>
  <link name="l213"/>
  <joint name="j213" type="fixed"><parent link="l212"/><child link="l213"/></joint>
  <link name="l214"/>
  <joint name="j214" type="fixed"><parent link="l213"/><child link="l214"/></joint>
  <link name="l215"/>
  <joint name="j215" type="fixed"><parent link="l214"/><child link="l215"/></joint>
  <link name="l216"/>
  <joint name="j216" type="fixed"><parent link="l215"/><child link="l216"/></joint>
  <link name="l217"/>
  <joint name="j217" type="fixed"><parent link="l216"/><child link="l217"/></joint>
  <link name="l218"/>
  <joint name="j218" type="fixed"><parent link="l217"/><child link="l218"/></joint>
  <link name="l219"/>
  <joint name="j219" type="fixed"><parent link="l218"/><child link="l219"/></joint>
  <link name="l220"/>
  <joint name="j220" type="fixed"><parent link="l219"/><child link="l220"/></joint>
  <link name="l221"/>
  <joint name="j221" type="fixed"><parent link="l220"/><child link="l221"/></joint>
  <link name="l222"/>
  <joint name="j222" type="fixed"><parent link="l221"/><child link="l222"/></joint>
  <link name="l223"/>
  <joint name="j223" type="fixed"><parent link="l222"/><child link="l223"/></joint>
  <link name="l224"/>
  <joint name="j224" type="fixed"><parent link="l223"/><child link="l224"/></joint>
  <link name="l225"/>
  <joint name="j225" type="fixed"><parent link="l224"/><child link="l225"/></joint>
  <link name="l226"/>
  <joint name="j226" type="fixed"><parent link="l225"/><child link="l226"/></joint>
  <link name="l227"/>
  <joint name="j227" type="fixed"><parent link="l226"/><child link="l227"/></joint>
  <link name="l228"/>
  <joint name="j228" type="fixed"><parent link="l227"/><child link="l228"/></joint>
  <link name="l229"/>
  <joint name="j229" type="fixed"><parent link="l228"/><child link="l229"/></joint>
  <link name="l230"/>
  <joint name="j230" type="fixed"><parent link="l229"/><child link="l230"/></joint>
  <link name="l231"/>
  <joint name="j231" type="fixed"><parent link="l230"/><child link="l231"/></joint>
  <link name="l232"/>
  <joint name="j232" type="fixed"><parent link="l231"/><child link="l232"/></joint>
  <link name="l233"/>
  <joint name="j233" type="fixed"><parent link="l232"/><child link="l233"/></joint>
  <link name="l234"/>
  <joint name="j234" type="fixed"><parent link="l233"/><child link="l234"/></joint>
  <link name="l235"/>
  <joint name="j235" type="fixed"><parent link="l234"/><child link="l235"/></joint>
  <link name="l236"/>
  <joint name="j236" type="fixed"><parent link="l235"/><child link="l236"/></joint>
  <link name="l237"/>
  <joint name="j237" type="fixed"><parent link="l236"/><child link="l237"/></joint>
  <link name="l238"/>
  <joint name="j238" type="fixed"><parent link="l237"/><child link="l238"/></joint>
  <link name="l239"/>
  <joint name="j239" type="fixed"><parent link="l238"/><child link="l239"/></joint>
  <link name="l240"/>
  <joint name="j240" type="fixed"><parent link="l239"/><child link="l240"/></joint>
  <link name="l241"/>
  <joint name="j241" type="fixed"><parent link="l240"/><child link="l241"/></joint>
  <link name="l242"/>
  <joint name="j242" type="fixed"><parent link="l241"/><child link="l242"/></joint>
  <link name="l243"/>
  <joint name="j243" type="fixed"><parent link="l242"/><child link="l243"/></joint>
  <link name="l244"/>
  <joint name="j244" type="fixed"><parent link="l243"/><child link="l244"/></joint>
  <link name="l245"/>
  <joint name="j245" type="fixed"><parent link="l244"/><child link="l245"/></joint>
  <link name="l246"/>
  <joint name="j246" type="fixed"><parent link="l245"/><child link="l246"/></joint>
  <link name="l247"/>
  <joint name="j247" type="fixed"><parent link="l246"/><child link="l247"/></joint>
  <link name="l248"/>
  <joint name="j248" type="fixed"><parent link="l247"/><child link="l248"/></joint>
  <link name="l249"/>
  <joint name="j249" type="fixed"><parent link="l248"/><child link="l249"/></joint>
  <link name="l250"/>
  <joint name="j250" type="fixed"><parent link="l249"/><child link="l250"/></joint>
  <link name="l251"/>
  <joint name="j251" type="fixed"><parent link="l250"/><child link="l251"/></joint>
  <link name="l252"/>
  <joint name="j252" type="fixed"><parent link="l251"/><child link="l252"/></joint>
  <link name="l253"/>
  <joint name="j253" type="fixed"><parent link="l252"/><child link="l253"/></joint>
  <link name="l254"/>
  <joint name="j254" type="fixed"><parent link="l253"/><child link="l254"/></joint>
  <link name="l255"/>
  <joint name="j255" type="fixed"><parent link="l254"/><child link="l255"/></joint>
  <link name="l256"/>
  <joint name="j256" type="fixed"><parent link="l255"/><child link="l256"/></joint>
  <link name="l257"/>
  <joint name="j257" type="fixed"><parent link="l256"/><child link="l257"/></joint>
  <link name="l258"/>
  <joint name="j258" type="fixed"><parent link="l257"/><child link="l258"/></joint>
  <link name="l259"/>
  <joint name="j259" type="fixed"><parent link="l258"/><child link="l259"/></joint>
  <link name="l260"/>
  <joint name="j260" type="fixed"><parent link="l259"/><child link="l260"/></joint>
  <link name="l261"/>
  <joint name="j261" type="fixed"><parent link="l260"/><child link="l261"/></joint>
  <link name="l262"/>
  <joint name="j262" type="fixed"><parent link="l261"/><child link="l262"/></joint>
  <link name="l263"/>
  <joint name="j263" type="fixed"><parent link="l262"/><child link="l263"/></joint>
  <link name="l264"/>
  <joint name="j264" type="fixed"><parent link="l263"/><child link="l264"/></joint>
  <link name="l265"/>
  <joint name="j265" type="fixed"><parent link="l264"/><child link="l265"/></joint>
  <link name="l266"/>
  <joint name="j266" type="fixed"><parent link="l265"/><child link="l266"/></joint>
  <link name="l267"/>
  <joint name="j267" type="fixed"><parent link="l266"/><child link="l267"/></joint>
  <link name="l268"/>
  <joint name="j268" type="fixed"><parent link="l267"/><child link="l268"/></joint>
  <link name="l269"/>
  <joint name="j269" type="fixed"><parent link="l268"/><child link="l269"/></joint>
  <link name="l270"/>
  <joint name="j270" type="fixed"><parent link="l269"/><child link="l270"/></joint>
  <link name="l271"/>
  <joint name="j271" type="fixed"><parent link="l270"/><child link="l271"/></joint>
  <link name="l272"/>
  <joint name="j272" type="fixed"><parent link="l271"/><child link="l272"/></joint>
  <link name="l273"/>
  <joint name="j273" type="fixed"><parent link="l272"/><child link="l273"/></joint>
  <link name="l274"/>
  <joint name="j274" type="fixed"><parent link="l273"/><child link="l274"/></joint>
  <link name="l275"/>
  <joint name="j275" type="fixed"><parent link="l274"/><child link="l275"/></joint>
  <link name="l276"/>
  <joint name="j276" type="fixed"><parent link="l275"/><child link="l276"/></joint>
  <link name="l277"/>
  <joint name="j277" type="fixed"><parent link="l276"/><child link="l277"/></joint>
  <link name="l278"/>
  <joint name="j278" type="fixed"><parent link="l277"/><child link="l278"/></joint>
  <link name="l279"/>
  <joint name="j279" type="fixed"><parent link="l278"/><child link="l279"/></joint>
  <link name="l280"/>
  <joint name="j280" type="fixed"><parent link="l279"/><child link="l280"/></joint>
  <link name="l281"/>
  <joint name="j281" type="fixed"><parent link="l280"/><child link="l281"/></joint>
  <link name="l282"/>
  <joint name="j282" type="fixed"><parent link="l281"/><child link="l282"/></joint>
  <link name="l283"/>
  <joint name="j283" type="fixed"><parent link="l282"/><child link="l283"/></joint>
  <link name="l284"/>
  <joint name="j284" type="fixed"><parent link="l283"/><child link="l284"/></joint>
  <link name="l285"/>
  <joint name="j285" type="fixed"><parent link="l284"/><child link="l285"/></joint>
  <link name="l286"/>
  <joint name="j286" type="fixed"><parent link="l285"/><child link="l286"/></joint>
  <link name="l287"/>
  <joint name="j287" type="fixed"><parent link="l286"/><child link="l287"/></joint>
  <link name="l288"/>
  <joint name="j288" type="fixed"><parent link="l287"/><child link="l288"/></joint>
  <link name="l289"/>
  <joint name="j289" type="fixed"><parent link="l288"/><child link="l289"/></joint>
  <link name="l290"/>
  <joint name="j290" type="fixed"><parent link="l289"/><child link="l290"/></joint>
  <link name="l291"/>
  <joint name="j291" type="fixed"><parent link="l290"/><child link="l291"/></joint>
  <link name="l292"/>
  <joint name="j292" type="fixed"><parent link="l291"/><child link="l292"/></joint>
  <link name="l293"/>
  <joint name="j293" type="fixed"><parent link="l292"/><child link="l293"/></joint>
  <link name="l294"/>
  <joint name="j294" type="fixed"><parent link="l293"/><child link="l294"/></joint>
  <link name="l295"/>
  <joint name="j295" type="fixed"><parent link="l294"/><child link="l295"/></joint>
  <link name="l296"/>
  <joint name="j296" type="fixed"><parent link="l295"/><child link="l296"/></joint>
  <link name="l297"/>
  <joint name="j297" type="fixed"><parent link="l296"/><child link="l297"/></joint>
  <link name="l298"/>
  <joint name="j298" type="fixed"><parent link="l297"/><child link="l298"/></joint>
  <link name="l299"/>
  <joint name="j299" type="fixed"><parent link="l298"/><child link="l299"/></joint>
</robot>
