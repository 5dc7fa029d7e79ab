<?xml version="1.0" encoding="UTF-8"?>
<!-- A hand-made CommonRoad scene for the tests: two lanes along x, a fork, three obstacles and a planning problem. -->
<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="ZAM_TwoLane-1_1_T-1">
  <location><geoNameId>-999</geoNameId><gpsLatitude>999.0</gpsLatitude><gpsLongitude>999.0</gpsLongitude></location>
  <scenarioTags><highway/></scenarioTags>
  <lanelet id="1">
    <leftBound><point><x>0</x><y>1.8</y></point><point><x>50</x><y>1.8</y></point><point><x>100</x><y>1.8</y></point></leftBound>
    <rightBound><point><x>0</x><y>-1.8</y></point><point><x>50</x><y>-1.8</y></point><point><x>100</x><y>-1.8</y></point></rightBound>
    <successor ref="3"/>
    <successor ref="4"/>
    <adjacentLeft ref="2" drivingDir="same"/>
  </lanelet>
  <lanelet id="2">
    <leftBound><point><x>0</x><y>5.4</y></point><point><x>100</x><y>5.4</y></point></leftBound>
    <rightBound><point><x>0</x><y>1.8</y></point><point><x>100</x><y>1.8</y></point></rightBound>
    <adjacentRight ref="1" drivingDir="same"/>
  </lanelet>
  <lanelet id="3">
    <leftBound><point><x>100</x><y>1.8</y></point><point><x>200</x><y>1.8</y></point></leftBound>
    <rightBound><point><x>100</x><y>-1.8</y></point><point><x>200</x><y>-1.8</y></point></rightBound>
    <predecessor ref="1"/>
  </lanelet>
  <lanelet id="4">
    <leftBound><point><x>100</x><y>1.8</y></point><point><x>135.35533905932738</x><y>-33.55533905932738</y></point></leftBound>
    <rightBound><point><x>100</x><y>-1.8</y></point><point><x>135.35533905932738</x><y>-37.155339059327375</y></point></rightBound>
    <predecessor ref="1"/>
  </lanelet>
  <staticObstacle id="11">
    <type>parkedVehicle</type>
    <shape><rectangle><length>4</length><width>2</width></rectangle></shape>
    <initialState><position><point><x>60</x><y>-3</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time></initialState>
  </staticObstacle>
  <dynamicObstacle id="10">
    <type>car</type>
    <shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape>
    <initialState><position><point><x>20</x><y>3.6</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time><velocity><exact>10</exact></velocity></initialState>
    <trajectory>
      <state><position><point><x>21</x><y>3.6</y></point></position><orientation><exact>0</exact></orientation><time><exact>1</exact></time><velocity><exact>10</exact></velocity></state>
      <state><position><point><x>22</x><y>3.6</y></point></position><orientation><exact>0</exact></orientation><time><exact>2</exact></time><velocity><exact>10</exact></velocity></state>
      <state><position><point><x>23</x><y>3.6</y></point></position><orientation><exact>0</exact></orientation><time><exact>3</exact></time><velocity><exact>10</exact></velocity></state>
    </trajectory>
  </dynamicObstacle>
  <dynamicObstacle id="12">
    <type>truck</type>
    <shape><circle><radius>1.5</radius></circle></shape>
    <initialState><position><point><x>-10</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>1</exact></time><velocity><exact>8</exact></velocity></initialState>
    <trajectory>
      <state><position><point><x>-9.2</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>2</exact></time><velocity><exact>8</exact></velocity></state>
    </trajectory>
  </dynamicObstacle>
  <planningProblem id="1">
    <initialState><position><point><x>0</x><y>0.5</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time><velocity><exact>10</exact></velocity></initialState>
    <goalState><time><intervalStart>0</intervalStart><intervalEnd>3</intervalEnd></time></goalState>
  </planningProblem>
</commonRoad>
