<robot name="r"><link name="maglev_base"/></robot>
